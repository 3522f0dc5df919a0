// Benchmark of the quasi-static path on the pair test (configs/pair_strength.toml, theta = 90,
// mu = 0: three latched staples, 165 spheres, 666 free dofs):
// - BM_PairRunFrictionless: the whole `tangle run ... --set solver.kind=quasistatic --set
//   contact.friction=0` (no VTK, no plots) up to the release of B, outputs included;
// - the parts of one Newton iteration on the latched start state: the Model's Hessian
//   assembly (BM_PairHessian, every bond Hessian recomputed), one bond Hessian
//   (BM_BondHessian), and the factorisation of the restricted Hessian (BM_PairFactorize).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "models/bond.hpp"
#include "models/dofs.hpp"
#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "solvers/sparse_cholesky.hpp"
#include "protocols/run.hpp"
#include "src/build/builder.hpp"
#include "protocols/scene.hpp"

namespace tangle {
namespace {

SceneSpec pair_scene() {
  return load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml",
                         {"output.vtk=false", "output.plots=false", "solver.kind=\"quasistatic\"",
                          "contact.friction=0.0"});
}

/// The latched pair at its start: model (its contacts and lag at the start), and a copy of the
/// state shifted rigidly by 1 nm (alternating the two makes every bond Hessian be recomputed).
struct Pair {
  SceneSpec scene = pair_scene();
  BuiltScene built = build_scene(scene);
  std::unique_ptr<Model> model;
  Spheres shifted;
};

const Pair& pair() {
  static const std::unique_ptr<Pair> p = [] {
    auto pr = std::make_unique<Pair>();
    pr->model = std::make_unique<Model>(pr->built.system, model_spec(pr->scene));
    pr->model->lag_normal_forces(pr->built.system.spheres);
    pr->shifted = pr->built.system.spheres;
    for (Vec3& x : pr->shifted.x) x += Vec3::Constant(1e-9);
    return pr;
  }();
  return *p;
}

void BM_PairRunFrictionless(benchmark::State& state) {
  const SceneSpec scene = pair_scene();
  const std::string out = (std::filesystem::temp_directory_path() / "tangle_bench_pair_qs").string();
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    benchmark::DoNotOptimize(run_job(scene, out));
  }
  std::filesystem::remove_all(out);
}

void BM_PairHessian(benchmark::State& state) {
  const Pair& p = pair();
  const Spheres* states[2] = {&p.built.system.spheres, &p.shifted};
  Eigen::SparseMatrix<double> H;
  int k = 0;
  for (auto _ : state) {
    p.model->hessian(*states[k ^= 1], H);
    benchmark::DoNotOptimize(H.valuePtr());
  }
  state.counters["bonds"] = double(p.built.system.bonds.size());
  state.counters["nnz"] = double(H.nonZeros());
}

void BM_BondHessian(benchmark::State& state) {
  const Pair& p = pair();
  const Spheres& s = p.built.system.spheres;
  const std::vector<Bond>& bonds = p.built.system.bonds;
  std::size_t k = 0;
  for (auto _ : state) {
    const Bond& b = bonds[k];
    benchmark::DoNotOptimize(bond_hessian(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j]));
    k = k + 1 == bonds.size() ? 0 : k + 1;
  }
}

void BM_PairFactorize(benchmark::State& state) {
  const Pair& p = pair();
  const Spheres& s = p.built.system.spheres;
  DofMask mask(s.size());  // as the quasi-static path: every prescribed group fixed
  for (const auto& [name, spheres] : p.built.groups)
    for (int i : spheres) mask.fix_sphere(i);
  Eigen::SparseMatrix<double> full, H;
  p.model->hessian(s, full);
  mask.restrict(full, H);
  const Eigen::VectorXd metric = Eigen::VectorXd::Ones(H.rows());
  SparseCholesky chol;
  for (auto _ : state) benchmark::DoNotOptimize(chol.factorize(H, &metric, 1e-6 * H.diagonal().cwiseAbs().mean()));
  state.counters["dofs"] = double(H.rows());
  state.counters["shifts"] = double(chol.stats().shifts) / double(state.iterations());
}

BENCHMARK(BM_PairRunFrictionless)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_PairHessian)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BondHessian)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_PairFactorize)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
