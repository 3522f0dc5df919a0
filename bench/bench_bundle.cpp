// Benchmarks on the bundle test's pile. The explicit path: wall time per sphere-step for
// N = 250, 500, 1000 and 2000 staples (1 and 2 OpenMP threads), with gravity, the box's walls
// and the claws. The quasi-static path, N = 100, 500 and 2000:
// - one CHOLMOD factorisation of the pile's step Hessian (the model's Hessian with its
//   projection, plus the proximal term) for each fill-reducing ordering and factor kind, with
//   the nonzeros of L per dof and the analysis' time; the same matrix by KLU, KINSOL's solver;
// - the parts of one Newton iteration of a proximal step (gradient, energy, Hessian assembly
//   with every bond recomputed, numerical factorisation with the analysis reused, solve,
//   retraction) and the memory of H and L per dof;
// - one whole proximal step (the minimisation the quasi-static solver repeats), by the Newton
//   minimiser and by KINSOL with its sparse LU (KLU), with the solvers' own options: loose
//   staples held by nothing but the proximal term, under gravity.
// The pile is the protocol's own insertion into the 100 x 42 mm box (its height scaled with N,
// at least 12 mm), after 1000 steps under gravity; with TANGLE_PILE_DIR set, a settled pile
// state DIR/poured_N.state written by a run of that N is used instead (its real contact density).
#include <benchmark/benchmark.h>
#include <klu.h>
#include <omp.h>

#include <chrono>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "protocols/scene.hpp"
#include "solvers/explicit_solver.hpp"
#include "solvers/kinsol_solver.hpp"
#include "solvers/newton_minimizer.hpp"
#include "solvers/quasistatic_problem.hpp"
#include "solvers/quasistatic_solver.hpp"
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

/// The pile sizes of the quasi-static benchmarks [staples].
const std::vector<int64_t> kQuasiStaticCounts = {100, 500, 2000};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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
  const double first = seconds_since(t0);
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
    ->ArgsProduct({kQuasiStaticCounts, {0, 1, 2, 3}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

/// KLU, KINSOL's linear solver, on the same step Hessian as BM_BundlePileFactorize (both
/// triangles: an LU does not assume symmetry): the analysis and first factorisation, then the
/// refactorisation on the same pattern that KINSOL's later iterations use, and the nonzeros of
/// L + U per dof.
void BM_BundlePileKluFactorize(benchmark::State& state) {
  Pile& p = pile(int(state.range(0)));
  Eigen::SparseMatrix<double> H = step_hessian(p);
  const int n = int(H.rows());
  klu_common common;
  klu_defaults(&common);
  const auto t0 = std::chrono::steady_clock::now();
  klu_symbolic* symbolic = klu_analyze(n, H.outerIndexPtr(), H.innerIndexPtr(), &common);
  klu_numeric* numeric = symbolic ? klu_factor(H.outerIndexPtr(), H.innerIndexPtr(), H.valuePtr(), symbolic, &common) : nullptr;
  const double first = seconds_since(t0);
  if (!numeric) {
    state.SkipWithError("KLU failed");
  } else {
    for (auto _ : state) benchmark::DoNotOptimize(klu_refactor(H.outerIndexPtr(), H.innerIndexPtr(), H.valuePtr(), symbolic, numeric, &common));
    state.counters["dofs"] = n;
    state.counters["LU_nnz_per_dof"] = double(numeric->lnz + numeric->unz) / n;
    state.counters["analysis_and_first_s"] = first;
  }
  klu_free_numeric(&numeric, &common);
  klu_free_symbolic(&symbolic, &common);
  state.SetLabel(p.source);
}
BENCHMARK(BM_BundlePileKluFactorize)
    ->ArgsProduct({kQuasiStaticCounts})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

/// A proximal step of the quasi-static path on a pile: every dof free (the claws are
/// boundaries), the contacts searched and the normal forces lagged at the pile's state, the
/// proximal stiffness and the solvers' options the solver's defaults.
struct ProximalStep {
  QuasiStaticOptions options;
  DofMask mask;
  ModelProblem problem;
  ProximalProblem proximal;

  explicit ProximalStep(Pile& p)
      : mask(p.built.system.spheres.size()),
        problem(p.built.system, *p.model, mask, default_scales(p.built.system, *p.model)),
        proximal(problem, options.proximal_stiffness * problem.force_scale() / problem.length_scale()) {
    Model& model = *p.model;
    const Spheres& s = p.built.system.spheres;
    model.find_contacts(s);
    model.begin_increment(s);
    model.lag_normal_forces(s);
    proximal.set_anchor();
  }
};

void BM_BundlePileNewtonIteration(benchmark::State& state) {
  Pile& p = pile(int(state.range(0)));
  omp_set_num_threads(1);
  ProximalStep step(p);
  MinimizationProblem& problem = step.proximal;
  problem.save();
  Eigen::VectorXd g;
  Eigen::SparseMatrix<double> H;
  SparseCholesky chol;
  problem.hessian(H);
  if (!chol.factorize(H)) state.SkipWithError(chol.last_error().c_str());
  enum { kGradient, kEnergy, kHessian, kFactorize, kSolve, kRetract, kParts };
  const char* const names[kParts] = {"gradient_ms", "energy_ms", "hessian_ms", "factorize_ms", "solve_ms",
                                     "retract_ms"};
  double seconds[kParts] = {};
  double sign = 1;
  for (auto _ : state) {
    auto t = std::chrono::steady_clock::now();
    auto lap = [&](int part) {
      const auto now = std::chrono::steady_clock::now();
      seconds[part] += std::chrono::duration<double>(now - t).count();
      t = now;
    };
    problem.gradient(g);
    lap(kGradient);
    benchmark::DoNotOptimize(problem.energy());
    lap(kEnergy);
    problem.hessian(H);
    lap(kHessian);
    if (!chol.factorize(H)) state.SkipWithError(chol.last_error().c_str());
    lap(kFactorize);
    const Eigen::VectorXd du = chol.solve(-g);
    lap(kSolve);
    // A step small enough to keep the contact pattern, alternating in sign so the state stays
    // put and every bond Hessian is recomputed in the next iteration.
    problem.apply_step((sign * 1e-6 * problem.length_scale() / std::max(du.lpNorm<Eigen::Infinity>(), 1e-300)) * du);
    sign = -sign;
    lap(kRetract);
  }
  problem.restore();
  const double iterations = double(state.iterations());
  for (int k = 0; k < kParts; ++k) state.counters[names[k]] = 1e3 * seconds[k] / iterations;
  const double dofs = double(H.rows());
  const CholeskyAnalysis a = chol.analysis();
  state.counters["dofs"] = dofs;
  state.counters["H_B_per_dof"] = double(H.nonZeros()) * 12 / dofs;  // a value and a row index per nonzero
  state.counters["L_B_per_dof"] = a.factor_nonzeros * 12 / dofs;
  state.SetLabel(p.source);
}
BENCHMARK(BM_BundlePileNewtonIteration)
    ->ArgsProduct({kQuasiStaticCounts})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

void BM_BundlePileProximalStep(benchmark::State& state) {
  Pile& p = pile(int(state.range(0)));
  omp_set_num_threads(1);
  ProximalStep step(p);
  const bool kinsol = state.range(1) == 1;
  NewtonMinimizer newton(newton_options(step.options));
  KinsolSolver kinsol_solver(kinsol_options(step.options));
  step.proximal.save();
  SolveResult r;
  for (auto _ : state) {
    step.proximal.restore();
    step.proximal.set_anchor();
    r = kinsol ? kinsol_solver.solve(step.proximal) : newton.solve(step.proximal);
  }
  step.proximal.restore();
  state.counters["converged"] = r.converged;
  state.counters["dofs"] = double(step.proximal.size());
  state.counters["iterations"] = r.iterations;
  state.counters["linear_solves"] = r.linear_solves;
  state.counters["shifts"] = r.shifts;
  if (!kinsol) {
    state.counters["analyses"] = double(newton.cholesky_stats().analyses);
    state.counters["factorizations"] = double(newton.cholesky_stats().factorizations);
  }
  state.counters["ms_per_iteration"] = 1e3 * r.wall_seconds / std::max(r.iterations, 1);
  state.SetLabel(p.source + (kinsol ? " kinsol: " : " newton: ") + r.reason);
}
BENCHMARK(BM_BundlePileProximalStep)
    ->ArgsProduct({kQuasiStaticCounts, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
