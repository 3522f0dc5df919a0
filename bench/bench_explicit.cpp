// Benchmark of the explicit path: wall time per sphere-step of ExplicitSolver::step() (force
// evaluation, Verlet update, neighbour-list maintenance) on the 2000-staple packing, with 1
// and 2 OpenMP threads. The packing is reset every 200 steps so that contacts stay realistic.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <memory>

#include "bench/packing.hpp"
#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "solvers/explicit_solver.hpp"

namespace tangle {
namespace {

void BM_ExplicitStep(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  static const SceneSpec scene = bench::staple_packing_scene();
  static const BuiltScene initial = build_scene(scene);
  BuiltScene built = initial;
  auto model = std::make_unique<Model>(built.system, model_spec(scene));
  auto solver = std::make_unique<ExplicitSolver>(built.system, *model, std::vector<PrescribedGroup>{}, ExplicitOptions{});
  long steps = 0, contacts = 0;
  for (auto _ : state) {
    if (steps > 0 && steps % 200 == 0) {
      state.PauseTiming();
      built = initial;
      model = std::make_unique<Model>(built.system, model_spec(scene));
      solver = std::make_unique<ExplicitSolver>(built.system, *model, std::vector<PrescribedGroup>{}, ExplicitOptions{});
      state.ResumeTiming();
    }
    solver->step();
    contacts += solver->last_stats().active_contacts;
    ++steps;
  }
  const double n = double(built.system.spheres.size());
  state.counters["spheres"] = n;
  state.counters["contacts_per_sphere"] = double(contacts) / double(steps) / n;
  // Seconds per sphere-step (shown with an SI prefix: "n" = nanoseconds).
  state.counters["per_sphere_step"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ExplicitStep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
