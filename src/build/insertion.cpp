#include "src/build/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Uniform double in [0, 1) from the top 53 bits of one draw of the engine.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

/// Orientation uniform on SO(3): a point uniform in the unit 4-ball (by rejection from the
/// cube), normalised, is a unit quaternion uniform on the 3-sphere. Only +, * and sqrt, which
/// IEEE arithmetic rounds the same everywhere; one draw per statement, in a fixed order.
Quat uniform_orientation(std::mt19937_64& rng) {
  for (;;) {
    Eigen::Vector4d p;
    for (int k = 0; k < 4; ++k) p[k] = uniform(rng, -1, 1);
    const double norm2 = p.squaredNorm();
    if (norm2 > 1 || norm2 < 1e-6) continue;  // outside the ball, or too close to its centre to normalise well
    p /= std::sqrt(norm2);
    return Quat(p[0], p[1], p[2], p[3]);
  }
}

/// Rotation vector of an orientation [deg], its angle in [0, 180].
Vec3 rotation_vector_deg(const Quat& q) {
  const Eigen::AngleAxisd rotation(q);
  return rotation.axis() * (rotation.angle() * 180.0 / kPi);
}

std::string box_text(const Box& box) {
  auto point = [](const Vec3& x) {
    return "[" + number_text(x.x()) + ", " + number_text(x.y()) + ", " + number_text(x.z()) + "]";
  };
  return point(box.min) + " to " + point(box.max) + " m";
}

bool inside(const Vec3& x, const Box& box) {
  return (x.array() >= box.min.array()).all() && (x.array() <= box.max.array()).all();
}

/// The sphere centres of the particles placed so far, in a dense cell grid over the region.
/// Cells are at least the contact distance wide, so a sphere's possible contacts lie in its
/// own cell and the 26 around it; they widen when the grid would hold many more cells than
/// the spheres to come (a tall, sparse region), which keeps its memory O(spheres).
class PlacedSpheres {
 public:
  PlacedSpheres(const Box& region, double contact_distance, std::size_t capacity)
      : origin_(region.min), contact2_(contact_distance * contact_distance) {
    TANGLE_CHECK(contact_distance > 0, "the contact distance of insertion must be positive");
    const Vec3 extent = region.max - region.min;
    auto cells_along = [&](int axis, double cell) { return std::max(1.0, std::floor(extent[axis] / cell)); };
    const double most_cells = 8.0 * static_cast<double>(capacity) + 4096;
    double cell = contact_distance;
    while (cells_along(0, cell) * cells_along(1, cell) * cells_along(2, cell) > most_cells) cell *= 1.5;
    for (int a = 0; a < 3; ++a) {
      dims_[a] = static_cast<int>(cells_along(a, cell));
      width_[a] = extent[a] / dims_[a];
    }
    head_.assign(static_cast<std::size_t>(dims_.prod()), -1);
    x_.reserve(capacity);
    next_.reserve(capacity);
  }

  /// Whether every one of `centres` is at least the contact distance from every placed sphere.
  bool clear_of(const std::vector<Vec3>& centres) const {
    for (const Vec3& x : centres) {
      const Eigen::Array3i c = cell_of(x);
      const Eigen::Array3i lo = (c - 1).max(0), hi = (c + 1).min(dims_ - 1);
      for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i)
            for (int s = head_[index(i, j, k)]; s >= 0; s = next_[s])
              if ((x_[s] - x).squaredNorm() < contact2_) return false;
    }
    return true;
  }

  void add(const std::vector<Vec3>& centres) {
    for (const Vec3& x : centres) {
      const Eigen::Array3i c = cell_of(x);
      int& head = head_[index(c[0], c[1], c[2])];
      next_.push_back(head);
      head = static_cast<int>(x_.size());
      x_.push_back(x);
    }
  }

 private:
  Eigen::Array3i cell_of(const Vec3& x) const {
    Eigen::Array3i c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>((x[a] - origin_[a]) / width_[a]), 0, dims_[a] - 1);
    return c;
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * dims_[1] + j) * dims_[0] + i;
  }

  Vec3 origin_, width_;
  Eigen::Array3i dims_;
  double contact2_;
  std::vector<int> head_;  ///< first placed sphere of each cell, -1 for none
  std::vector<int> next_;  ///< next placed sphere of the same cell, -1 for none
  std::vector<Vec3> x_;    ///< placed sphere centres [m]
};

void check_options(const InsertionOptions& o) {
  if (o.count < 0)
    throw InputError("insertion of " + std::to_string(o.count) + " particles: give a count of zero or more");
  if (!((o.region.max - o.region.min).array() > 0).all() || !o.region.min.allFinite() || !o.region.max.allFinite())
    throw InputError("insertion region " + box_text(o.region) + " is empty: give a max above the min on every axis");
  if (!(o.gap >= 0) || !std::isfinite(o.gap))
    throw InputError("insertion gap " + number_text(o.gap) + " m: give a finite gap of zero or more");
  if (!(o.wall_gap >= 0) || !std::isfinite(o.wall_gap))
    throw InputError("insertion wall gap " + number_text(o.wall_gap) + " m: give a finite gap of zero or more");
  if (o.attempts_per_particle < 1)
    throw InputError("insertion with " + std::to_string(o.attempts_per_particle) +
                     " attempts per particle: give at least one");
}

/// One draw of a particle: an orientation, then a position uniform over those that keep its
/// sphere centres in `allowed`. Returns whether it fits there clear of the placed spheres;
/// `centres` receives its sphere centres (world frame).
bool draw_placement(std::mt19937_64& rng, const std::vector<Vec3>& local, const Box& allowed,
                    const PlacedSpheres& placed, PlacementSpec& placement, std::vector<Vec3>& centres) {
  placement.rotation_deg = rotation_vector_deg(uniform_orientation(rng));
  const Quat R = placement_rotation(placement.rotation_deg);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t k = 0; k < local.size(); ++k) {
    centres[k] = R * local[k];
    lo = lo.cwiseMin(centres[k]);
    hi = hi.cwiseMax(centres[k]);
  }
  const Vec3 from = allowed.min - lo, to = allowed.max - hi;
  if (!((to - from).array() >= 0).all()) return false;  // this orientation does not fit in the region
  for (int a = 0; a < 3; ++a) placement.position[a] = uniform(rng, from[a], to[a]);
  for (Vec3& x : centres) {
    x = placement.position + x;  // the builder's expression for the sphere's position
    if (!inside(x, allowed)) return false;
  }
  return placed.clear_of(centres);
}

InputError region_full(const ShapeSpec& shape, const InsertionOptions& o, std::size_t placed) {
  return InputError("insertion placed " + std::to_string(placed) + " of " + std::to_string(o.count) +
                    " particles of shape '" + shape.name + "' in the region " + box_text(o.region) +
                    " (no place for the next in " + std::to_string(o.attempts_per_particle) +
                    " attempts): give a larger region or fewer particles" + (o.gap > 0 ? ", or a smaller gap" : ""));
}

}  // namespace

std::vector<PlacementSpec> insert_particles(const ShapeSpec& shape, const InsertionOptions& options) {
  check_options(options);
  const std::vector<Vec3> local = sphere_centres(shape);
  const double clearance = 0.5 * shape.sphere_diameter + options.wall_gap;
  const Box allowed{options.region.min + Vec3::Constant(clearance), options.region.max - Vec3::Constant(clearance)};
  PlacedSpheres placed(options.region, shape.sphere_diameter + options.gap,
                       local.size() * static_cast<std::size_t>(options.count));
  std::mt19937_64 rng(options.seed);
  std::vector<Vec3> centres(local.size());
  std::vector<PlacementSpec> placements;
  while (static_cast<int>(placements.size()) < options.count) {
    PlacementSpec placement;
    int attempt = 0;
    while (attempt < options.attempts_per_particle && !draw_placement(rng, local, allowed, placed, placement, centres))
      ++attempt;
    if (attempt == options.attempts_per_particle) throw region_full(shape, options, placements.size());
    placed.add(centres);
    placement.name = shape.name + "_" + std::to_string(placements.size());
    placement.shape = shape.name;
    placements.push_back(std::move(placement));
  }
  return placements;
}

double pile_height(const Spheres& spheres, const Box& container, double fraction) {
  if (!(fraction > 0 && fraction <= 1))
    throw InputError("pile height at a fraction " + number_text(fraction) + ": give a fraction in (0, 1]");
  TANGLE_CHECK(spheres.size() > 0, "the height of a pile of no spheres");
  std::vector<double> tops(spheres.size());
  for (std::size_t i = 0; i < spheres.size(); ++i) tops[i] = spheres.x[i].z() + spheres.radius[i] - container.min.z();
  // The count of spheres that must lie below; the small subtraction absorbs the rounding of
  // fraction * n where it is a whole number.
  const double n = static_cast<double>(tops.size());
  const auto below = static_cast<std::size_t>(std::max(1.0, std::ceil(fraction * n - 1e-6)));
  std::nth_element(tops.begin(), tops.begin() + (below - 1), tops.end());
  return tops[below - 1];
}

double wire_volume(const System& system, const SceneSpec& scene) {
  double volume = 0;
  for (const Particle& p : system.particles) {
    const auto shape = scene.shapes.find(p.shape);
    TANGLE_CHECK(shape != scene.shapes.end(), "particle '" + p.name + "' has a shape '" + p.shape +
                                                  "' the scene does not define");
    double length = 0;
    for (int b = p.first_bond; b < p.first_bond + p.bond_count; ++b) length += system.bonds[b].r0;
    volume += shape->second.section.area() * length;
  }
  return volume;
}

double packing_fraction(const System& system, const SceneSpec& scene, const Box& container, double fraction) {
  const Vec3 extent = container.max - container.min;
  if (!(extent.x() > 0 && extent.y() > 0))
    throw InputError("container " + box_text(container) + " has no footprint: give a max above the min in x and y");
  const double height = pile_height(system.spheres, container, fraction);
  TANGLE_CHECK(height > 0, "a pile whose top lies below the container's floor");
  return wire_volume(system, scene) / (extent.x() * extent.y() * height);
}

}  // namespace tangle
