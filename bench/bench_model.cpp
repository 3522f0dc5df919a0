// Benchmark of the mechanical model on a bundle-sized packing: 2000 staples of 55 spheres
// (about 110 000 spheres) placed on a jittered grid in the paper's 100 x 42 x 35 mm box with
// random orientations, so that neighbouring staples interpenetrate and touch.
// Measures the explicit force evaluation (Model::accumulate_forces: bonds, Hertz contacts,
// friction history, damping) and the quasi-static gradient and sparse Hessian assembly, with
// 1 and 2 OpenMP threads.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "models/model.hpp"
#include "tests/models/fixtures.hpp"

namespace tangle {
namespace {

constexpr double kD = 0.45e-3;

/// Staple backbone (crown 12.27 mm, legs 5.78 mm, theta = 90 deg) sampled at spacing <= d.
std::vector<Vec3> staple_points() {
  const double l = 12.27e-3, w = 5.78e-3;
  const Vec3 corners[4] = {Vec3(-l / 2, 0, -w), Vec3(-l / 2, 0, 0), Vec3(l / 2, 0, 0), Vec3(l / 2, 0, -w)};
  std::vector<Vec3> p{corners[0]};
  for (int s = 0; s < 3; ++s) {
    const int m = static_cast<int>(std::ceil((corners[s + 1] - corners[s]).norm() / kD - 1e-9));
    for (int k = 1; k <= m; ++k) p.push_back(corners[s] + (corners[s + 1] - corners[s]) * (double(k) / m));
  }
  return p;
}

/// Candidate pairs by a cell list: i < j, may_contact, centre distance < r_i + r_j + skin.
PairList candidate_pairs(const System& sys, double skin) {
  const auto& x = sys.spheres.x;
  const double cell = kD + skin;
  auto coord = [&](const Vec3& p) {
    return Eigen::Vector3i(int(std::floor(p.x() / cell)), int(std::floor(p.y() / cell)), int(std::floor(p.z() / cell)));
  };
  auto key = [](const Eigen::Vector3i& c) {
    return (std::int64_t(c.x() + (1 << 20)) << 42) | (std::int64_t(c.y() + (1 << 20)) << 21) | std::int64_t(c.z() + (1 << 20));
  };
  std::vector<std::pair<std::int64_t, int>> order(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) order[i] = {key(coord(x[i])), int(i)};
  std::sort(order.begin(), order.end());
  PairList pairs;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3i c = coord(x[i]);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int64_t k = key(c + Eigen::Vector3i(dx, dy, dz));
          auto it = std::lower_bound(order.begin(), order.end(), std::make_pair(k, -1));
          for (; it != order.end() && it->first == k; ++it) {
            const int j = it->second;
            if (j <= int(i) || !sys.may_contact(int(i), j)) continue;
            const double reach = sys.spheres.radius[i] + sys.spheres.radius[j] + skin;
            if ((x[i] - x[j]).squaredNorm() < reach * reach) pairs.emplace_back(int(i), j);
          }
        }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

struct Packing {
  System sys;
  SceneSpec scene;
  PairList pairs;
  std::unique_ptr<Model> model;
  ContactHistory history;
  int active = 0;
};

const Packing& packing() {
  static const std::unique_ptr<Packing> p = [] {
    auto pk = std::make_unique<Packing>();
    const std::vector<Vec3> shape = staple_points();
    const BeamStiffness st = test::rectangular_section(0.48e-3, 0.43e-3);
    const double mass = 7850 * 0.48e-3 * 0.43e-3 * kD;
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> u(-1, 1);
    const int nx = 20, ny = 10, nz = 10;
    const Vec3 box(100e-3, 42e-3, 35e-3), cell(box.x() / nx, box.y() / ny, box.z() / nz);
    int id = 0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
        for (int k = 0; k < nz; ++k) {
          const Vec3 centre = cell.cwiseProduct(Vec3(i + 0.5 + 0.4 * u(rng), j + 0.5 + 0.4 * u(rng), k + 0.5 + 0.4 * u(rng)));
          const Quat q = Quat::UnitRandom();
          std::vector<Vec3> pts;
          for (const Vec3& s : shape) pts.push_back(centre + q * s);
          test::add_chain(pk->sys, "staple" + std::to_string(id++), pts, 0.5 * kD, st, q * Vec3::UnitY(),
                          std::vector<Quat>(pts.size(), q), mass, false);
        }
    pk->sys.exclusions.finalize();
    for (std::size_t i = 0; i < pk->sys.spheres.size(); ++i)
      pk->sys.spheres.v[i] = 1e-3 * Vec3(u(rng), u(rng), u(rng));
    pk->scene.contact.friction = 0.3;
    pk->pairs = candidate_pairs(pk->sys, 0.1 * kD);
    pk->model = std::make_unique<Model>(pk->sys, pk->scene);
    pk->history.rebind(pk->pairs);
    pk->model->set_increment_start(pk->sys.spheres);
    pk->model->lag_normal_forces(pk->sys.spheres, pk->pairs, pk->history);
    for (double fn : pk->history.fn) pk->active += fn > 0;
    return pk;
  }();
  return *p;
}

void counters(benchmark::State& state, const Packing& p) {
  const double n = double(state.iterations());
  state.counters["spheres"] = double(p.sys.spheres.size());
  state.counters["pairs"] = double(p.pairs.size());
  state.counters["contacts"] = double(p.active);
  state.counters["spheres/s"] = benchmark::Counter(n * p.sys.spheres.size(), benchmark::Counter::kIsRate);
  state.counters["contacts/s"] = benchmark::Counter(n * p.active, benchmark::Counter::kIsRate);
}

void BM_AccumulateForces(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const Packing& p = packing();
  Model model(p.sys, p.scene);
  ContactHistory h = p.history;
  std::vector<Vec3> f, t;
  for (auto _ : state) {
    model.accumulate_forces(p.sys.spheres, p.pairs, h, 1e-8, f, t);
    benchmark::DoNotOptimize(f.data());
  }
  counters(state, p);
}

void BM_Gradient(benchmark::State& state) {
  const Packing& p = packing();
  for (auto _ : state) benchmark::DoNotOptimize(p.model->gradient(p.sys.spheres, p.pairs, p.history));
  counters(state, p);
}

void BM_HessianAssembly(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const Packing& p = packing();
  Eigen::SparseMatrix<double> H;
  for (auto _ : state) {
    p.model->hessian(p.sys.spheres, p.pairs, p.history, H);  // storage reused, as in Newton
    benchmark::DoNotOptimize(H.valuePtr());
  }
  state.counters["nnz"] = double(H.nonZeros());
  counters(state, p);
}

BENCHMARK(BM_AccumulateForces)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gradient)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HessianAssembly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
