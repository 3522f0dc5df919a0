// Benchmark of the mechanical model on the bundle-sized packing of bench/packing.hpp (2000
// staples, about 110 000 spheres, interpenetrating neighbours so that there are contacts).
// Measures the explicit force evaluation (Model::accumulate_forces: bonds, Hertz contacts,
// friction history, damping), the bond forces alone on one thread (ns per bond), and the
// quasi-static gradient and sparse Hessian assembly, with 1 and 2 OpenMP threads.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <memory>

#include "bench/packing.hpp"
#include "models/bond_term.hpp"
#include "models/model.hpp"
#include "models/model_spec.hpp"

namespace tangle {
namespace {

struct Packing {
  SceneSpec scene;
  BuiltScene built;
  ModelSpec spec;
  std::unique_ptr<Model> model;
  std::size_t pairs = 0;
  int active = 0;
};

const Packing& packing() {
  static const std::unique_ptr<Packing> p = [] {
    auto pk = std::make_unique<Packing>();
    pk->scene = bench::staple_packing_scene();
    pk->built = build_scene(pk->scene);
    pk->spec = model_spec(pk->scene);
    pk->spec.skin = 0.1 * pk->scene.shapes.at("staple").sphere_diameter;
    pk->model = std::make_unique<Model>(pk->built.system, pk->spec);
    pk->model->lag_normal_forces(pk->built.system.spheres);
    pk->pairs = pk->model->pairs().size();
    for (double fn : pk->model->sphere_contacts()->history().fn) pk->active += fn > 0;
    return pk;
  }();
  return *p;
}

void counters(benchmark::State& state, const Packing& p) {
  const double n = double(state.iterations());
  state.counters["spheres"] = double(p.built.system.spheres.size());
  state.counters["pairs"] = double(p.pairs);
  state.counters["contacts"] = double(p.active);
  state.counters["spheres/s"] = benchmark::Counter(n * p.built.system.spheres.size(), benchmark::Counter::kIsRate);
  state.counters["contacts/s"] = benchmark::Counter(n * p.active, benchmark::Counter::kIsRate);
}

void BM_AccumulateForces(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const Packing& p = packing();
  Model model(p.built.system, p.spec);
  std::vector<Vec3> f, t;
  for (auto _ : state) {
    model.accumulate_forces(p.built.system.spheres, 1e-8, f, t);
    benchmark::DoNotOptimize(f.data());
  }
  counters(state, p);
}

void BM_BondForces(benchmark::State& state) {
  const Packing& p = packing();
  const Spheres& s = p.built.system.spheres;
  BondTerm bonds(p.built.system);
  std::vector<Vec3> f(s.size(), Vec3::Zero()), t(s.size(), Vec3::Zero());
  ForceStats stats;
  ForceBuffers buffers{f.data(), t.data(), stats, 0};
  for (auto _ : state) {
    bonds.add_stencil_forces(s, 1e-8, buffers);  // outside a parallel region: one thread
    benchmark::DoNotOptimize(f.data());
  }
  state.counters["bonds"] = double(p.built.system.bonds.size());
  state.counters["s/bond"] = benchmark::Counter(double(p.built.system.bonds.size()),
                                                benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Gradient(benchmark::State& state) {
  const Packing& p = packing();
  for (auto _ : state) benchmark::DoNotOptimize(p.model->gradient(p.built.system.spheres));
  counters(state, p);
}

void BM_HessianAssembly(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const Packing& p = packing();
  // Alternate between the packing and a rigid shift of it, so that no bond Hessian is reused
  // (the Model keeps those whose spheres did not move): the cost of a Newton iteration.
  Spheres shifted = p.built.system.spheres;
  for (Vec3& x : shifted.x) x += Vec3::Constant(1e-9);
  const Spheres* states[2] = {&p.built.system.spheres, &shifted};
  Eigen::SparseMatrix<double> H;
  int k = 0;
  for (auto _ : state) {
    p.model->hessian(*states[k ^= 1], H);  // storage reused, as in Newton
    benchmark::DoNotOptimize(H.valuePtr());
  }
  state.counters["nnz"] = double(H.nonZeros());
  counters(state, p);
}

BENCHMARK(BM_AccumulateForces)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BondForces)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gradient)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HessianAssembly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
