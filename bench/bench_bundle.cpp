// Benchmarks on the bundle test's pile. The explicit path: wall time per sphere-step for
// N = 250, 500, 1000 and 2000 staples (1 and 2 OpenMP threads), with gravity, the box's walls
// and the claws. The quasi-static path: one CHOLMOD factorisation of the pile's step Hessian
// (the model's Hessian with its projection, plus the proximal term) for each fill-reducing
// ordering and factor kind, with the nonzeros of L per dof and the analysis' time. The pile is
// the protocol's own insertion into the 100 x 42 mm box (its height scaled with N, at least
// 12 mm), after 1000 steps under gravity; with TANGLE_PILE_DIR set, a settled pile state
// DIR/poured_N.state written by a run of that N is used instead (its real contact density).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <chrono>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "protocols/scene.hpp"
#include "solvers/explicit_solver.hpp"
#include "solvers/sparse_cholesky.hpp"
#include "src/build/builder.hpp"
#include "src/io/state_file.hpp"

namespace tangle {
namespace {

std::string pile_scene(int n) {
  const double height = std::max(12e-3, 35e-3 * n / 2000.0);
  return "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
         "[shapes.staple]\nkind = \"staple\"\ntheta = 60.0\n"
         "[contact]\nfriction = 0.3\nrestitution = 0.5\n"
         "[bundle_test]\nshape = \"staple\"\ncount = " + std::to_string(n) +
         "\nbox = [100e-3, 42e-3, " + std::to_string(height) + "]\n[solver]\nmass_scale = 100.0\n";
}

struct Pile {
  SceneSpec scene;
  BuiltScene built;
  std::unique_ptr<Model> model;
  std::unique_ptr<ExplicitSolver> solver;
  std::string source;
};

/// The pile of N staples, made once per N.
Pile& pile(int n) {
  static std::map<int, std::unique_ptr<Pile>> piles;
  auto& p = piles[n];
  if (p) return *p;
  p = std::make_unique<Pile>();
  p->scene = load_scene_text(pile_scene(n), "<bundle pile>");
  p->built = build_scene(p->scene);
  scale_masses(p->built.system.spheres, 100.0);
  p->model = std::make_unique<Model>(p->built.system, model_spec(p->scene));
  const char* dir = std::getenv("TANGLE_PILE_DIR");
  const std::string state = dir ? std::string(dir) + "/poured_" + std::to_string(n) + ".state" : "";
  if (!state.empty() && std::filesystem::exists(state)) {
    StateReader in(state);
    read_spheres(in, p->built.system);
    p->model->read_state(in);
    p->source = "settled";
  }
  p->solver = std::make_unique<ExplicitSolver>(p->built.system, *p->model, std::vector<PrescribedGroup>{}, ExplicitOptions{});
  if (p->source.empty()) {
    for (int k = 0; k < 1000; ++k) p->solver->step();
    p->source = "inserted";
  }
  return *p;
}

void BM_BundlePileStep(benchmark::State& state) {
  Pile& p = pile(int(state.range(0)));
  omp_set_num_threads(int(state.range(1)));
  long steps = 0, contacts = 0;
  for (auto _ : state) {
    p.solver->step();
    contacts += p.solver->last_stats().active_contacts;
    ++steps;
  }
  const double n = double(p.built.system.spheres.size());
  state.counters["spheres"] = n;
  state.counters["contacts_per_sphere"] = double(contacts) / double(steps) / n;
  state.counters["per_sphere_step"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(p.source);
}
BENCHMARK(BM_BundlePileStep)
    ->ArgsProduct({{250, 500, 1000, 2000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

/// The step Hessian of a pile at its state, as the quasi-static path factorises it.
Eigen::SparseMatrix<double> step_hessian(Pile& p) {
  Model& model = *p.model;
  const Spheres& s = p.built.system.spheres;
  model.find_contacts(s);
  model.begin_increment(s);
  model.lag_normal_forces(s);
  Eigen::SparseMatrix<double> H;
  model.hessian(s, H);
  model.add_projection(s, H);
  const double k_p = 1e-4 * model.normal_law().K_n;  // the proximal term's default, over the force/length scale
  for (Eigen::Index i = 0; i < H.rows(); ++i)
    if (i % kDofsPerSphere < 3) H.coeffRef(i, i) += k_p;
  H.makeCompressed();
  return H;
}

const char* const kOrderings[] = {"auto", "amd", "metis", "nesdis"};
const char* const kKinds[] = {"auto", "supernodal", "simplicial"};

void BM_BundlePileFactorize(benchmark::State& state) {
  Pile& p = pile(int(state.range(0)));
  static std::map<int, Eigen::SparseMatrix<double>> hessians;
  if (!hessians.count(int(state.range(0)))) hessians[int(state.range(0))] = step_hessian(p);
  const Eigen::SparseMatrix<double>& H = hessians[int(state.range(0))];
  CholeskyOptions o;
  o.ordering = static_cast<CholeskyOptions::Ordering>(state.range(1));
  o.kind = static_cast<CholeskyOptions::Kind>(state.range(2));
  SparseCholesky chol(o);
  const auto t0 = std::chrono::steady_clock::now();
  if (!chol.factorize(H)) state.SkipWithError(chol.last_error().c_str());
  const double first = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto _ : state) benchmark::DoNotOptimize(chol.factorize(H));
  const CholeskyAnalysis a = chol.analysis();
  const double dofs = double(H.rows());
  state.counters["dofs"] = dofs;
  state.counters["H_nnz_per_dof"] = double(H.nonZeros()) / dofs;
  state.counters["L_nnz_per_dof"] = a.factor_nonzeros / dofs;
  state.counters["L_MB"] = a.factor_nonzeros * 12 / 1e6;  // a value and a row index per nonzero
  state.counters["Gflop"] = a.flops / 1e9;
  state.counters["analysis_and_first_s"] = first;
  state.counters["shifts"] = double(chol.stats().shifts);
  state.SetLabel(p.source + " " + kOrderings[state.range(1)] + "->" + a.ordering + " " + kKinds[state.range(2)] +
                 "->" + (a.supernodal ? "supernodal" : "simplicial"));
}
BENCHMARK(BM_BundlePileFactorize)
    ->ArgsProduct({{250, 500, 2000}, {0, 1, 2, 3}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
