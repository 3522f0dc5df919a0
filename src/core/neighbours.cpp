#include "src/core/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "src/core/errors.hpp"
#include "src/core/parallel.hpp"

namespace tangle {

NeighbourList::NeighbourList(double skin, bool self_contact) : skin_(skin), self_contact_(self_contact) {
  TANGLE_CHECK(skin >= 0 && std::isfinite(skin), "neighbour skin must be finite and non-negative");
}

bool moved_beyond(const std::vector<Vec3>& x, const std::vector<Vec3>& x0, double distance) {
  TANGLE_CHECK(x.size() == x0.size(), "moved_beyond needs arrays of one size");
  const long n = static_cast<long>(x.size());
  const double limit2 = distance * distance;
  bool moved = false;
#pragma omp parallel for schedule(static) reduction(|| : moved) num_threads(threads_for_work(x.size()))
  for (long i = 0; i < n; ++i) moved = moved || (x[i] - x0[i]).squaredNorm() > limit2;
  return moved;
}

bool NeighbourList::needs_rebuild(const Spheres& spheres) const {
  if (builds_ == 0 || x_at_build_.size() != spheres.size()) return true;
  return moved_beyond(spheres.x, x_at_build_, 0.5 * skin_);
}

bool NeighbourList::update(const System& system) {
  if (!needs_rebuild(system.spheres)) return false;
  build(system);
  return true;
}

void NeighbourList::build(const System& system) { build(system, system.spheres); }

void NeighbourList::build(const System& system, const Spheres& s) {
  const std::size_t n = s.size();
  pairs_.clear();
  x_at_build_ = s.x;
  ++builds_;
  if (n < 2) return;

  Vec3 lo = s.x[0], hi = s.x[0];
  double r_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    TANGLE_CHECK(s.x[i].allFinite(), "sphere " + std::to_string(i) + " of particle " +
                                         std::to_string(s.particle[i]) + " has a non-finite position");
    lo = lo.cwiseMin(s.x[i]);
    hi = hi.cwiseMax(s.x[i]);
    r_max = std::max(r_max, s.radius[i]);
  }
  // Cells at least as wide as the largest cutoff; coarsen when the grid would be much
  // larger than the number of spheres (scattered spheres), which keeps memory O(N).
  double cell = 2 * r_max + skin_;
  const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(cell));
  Eigen::Array3i dims;
  for (;;) {
    for (int a = 0; a < 3; ++a) dims[a] = std::max(1, static_cast<int>(extent[a] / cell));
    const double cells = double(dims[0]) * dims[1] * dims[2];
    if (cells <= 4.0 * n + 1024) break;
    cell *= 1.5;
  }
  const Vec3 width(extent.x() / dims[0], extent.y() / dims[1], extent.z() / dims[2]);
  auto cell_coord = [&](const Vec3& x) {
    Eigen::Array3i c;
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((x[a] - lo[a]) / width[a]), 0, dims[a] - 1);
    return c;
  };
  auto cell_index = [&](const Eigen::Array3i& c) { return (c[2] * dims[1] + c[1]) * dims[0] + c[0]; };

  const int cell_count = dims[0] * dims[1] * dims[2];
  std::vector<int> start(cell_count + 1, 0), order(n), home(n);
  for (std::size_t i = 0; i < n; ++i) ++start[(home[i] = cell_index(cell_coord(s.x[i]))) + 1];
  for (int c = 0; c < cell_count; ++c) start[c + 1] += start[c];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[home[i]]++] = static_cast<int>(i);
  }

  for (std::size_t ii = 0; ii < n; ++ii) {
    const int i = static_cast<int>(ii);
    const Eigen::Array3i c = cell_coord(s.x[i]);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Array3i nb = c + Eigen::Array3i(dx, dy, dz);
          if ((nb < 0).any() || (nb >= dims).any()) continue;
          const int cid = cell_index(nb);
          for (int k = start[cid]; k < start[cid + 1]; ++k) {
            const int j = order[k];
            if (j <= i) continue;
            const double cutoff = s.radius[i] + s.radius[j] + skin_;
            if ((s.x[j] - s.x[i]).squaredNorm() < cutoff * cutoff && system.may_contact(i, j, self_contact_))
              pairs_.emplace_back(i, j);
          }
        }
  }
  std::sort(pairs_.begin(), pairs_.end());
}

std::vector<SpherePair> brute_force_pairs(const System& system, double skin, bool self_contact) {
  const Spheres& s = system.spheres;
  std::vector<SpherePair> pairs;
  for (int i = 0; i < static_cast<int>(s.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(s.size()); ++j) {
      const double cutoff = s.radius[i] + s.radius[j] + skin;
      if ((s.x[j] - s.x[i]).squaredNorm() < cutoff * cutoff && system.may_contact(i, j, self_contact))
        pairs.emplace_back(i, j);
    }
  return pairs;
}

void NeighbourList::restore(std::vector<SpherePair> pairs, std::vector<Vec3> positions_at_build, long builds) {
  pairs_ = std::move(pairs);
  x_at_build_ = std::move(positions_at_build);
  builds_ = builds;
}

std::vector<std::pair<int, int>> pairs_within(const std::vector<Vec3>& points, double radius) {
  TANGLE_CHECK(radius > 0 && std::isfinite(radius), "pair search radius must be positive and finite");
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(points.size());
  if (n < 2) return pairs;
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& x : points) {
    TANGLE_CHECK(x.allFinite(), "pair search on a non-finite point");
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  // Cells at least `radius` wide, so that pairs lie in the same or adjacent cells; wider
  // when the points are so scattered that cell coordinates would not fit 21 bits.
  constexpr std::int64_t kCoordLimit = 1 << 20;
  const double width = std::max(radius, (hi - lo).maxCoeff() / kCoordLimit);
  auto coord = [&](const Vec3& x, int a) { return static_cast<std::int64_t>((x[a] - lo[a]) / width); };
  auto key = [](std::int64_t cx, std::int64_t cy, std::int64_t cz) { return cx | (cy << 21) | (cz << 42); };

  // Points sorted by cell key: a cell's points are one contiguous run.
  std::vector<std::pair<std::int64_t, int>> cells(n);
  for (int i = 0; i < n; ++i) cells[i] = {key(coord(points[i], 0), coord(points[i], 1), coord(points[i], 2)), i};
  std::sort(cells.begin(), cells.end());

  const double r2 = radius * radius;
  for (int i = 0; i < n; ++i) {
    const std::int64_t cx = coord(points[i], 0), cy = coord(points[i], 1), cz = coord(points[i], 2);
    for (std::int64_t dz = -1; dz <= 1; ++dz)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          if (cx + dx < 0 || cy + dy < 0 || cz + dz < 0) continue;
          const std::int64_t k = key(cx + dx, cy + dy, cz + dz);
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(k, i + 1));
          for (; it != cells.end() && it->first == k; ++it)
            if ((points[it->second] - points[i]).squaredNorm() <= r2) pairs.emplace_back(i, it->second);
        }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace tangle
