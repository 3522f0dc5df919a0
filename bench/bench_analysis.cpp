// Benchmark of the entanglement and force-chain analysis of one state of the bundle-sized
// packing of bench/packing.hpp (2000 paper staples, about 110 000 spheres). The units have no
// physics, so their inputs are synthetic and seeded: bond axial forces drawn per staple from a
// skewed distribution, and a Hooke force on the overlap of each sphere contact between two
// staples. The whole per-state pipeline of `tangle analyze` (reading a state file into the
// system and model a run builds, then every analysis, protocols/state_analysis.hpp) runs on
// the same packing with each staple stretched by a strain of its own, so that its bonds carry
// forces from the model.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>
#include <utility>

#include "bench/packing.hpp"
#include "protocols/run.hpp"
#include "protocols/state_analysis.hpp"
#include "src/analysis/burr_fit.hpp"
#include "src/analysis/entanglement.hpp"
#include "src/analysis/force_chains.hpp"
#include "src/analysis/staple_forces.hpp"
#include "src/core/neighbours.hpp"
#include "src/io/state_file.hpp"

namespace tangle {
namespace {

struct Pile {
  BuiltScene built;
  std::vector<analysis::StapleVertices> vertices;
  std::vector<double> bond_force;
  std::vector<analysis::StapleContact> contacts;
  double pinball = 0;
};

/// Bond forces: a log-normal level per staple, some staples compressed, 10 % noise per bond.
std::vector<double> synthetic_bond_forces(const System& system) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> level(0.0, 1.0);
  std::normal_distribution<double> noise(1.0, 0.1);
  std::vector<double> force(system.bonds.size());
  for (const Particle& p : system.particles) {
    const double f = level(rng) - 0.3;
    for (int b = p.first_bond; b < p.first_bond + p.bond_count; ++b) force[b] = f * noise(rng);
  }
  return force;
}

/// One contact per touching pair of staples: the summed Hooke force of their sphere overlaps.
std::vector<analysis::StapleContact> synthetic_contacts(const System& system, double sphere_diameter) {
  NeighbourList neighbours(0.1 * sphere_diameter);
  neighbours.build(system);
  std::map<std::pair<int, int>, double> pair_force;
  const Spheres& s = system.spheres;
  for (const auto& [i, j] : neighbours.pairs()) {
    const int a = s.particle[i], b = s.particle[j];
    const double overlap = s.radius[i] + s.radius[j] - (s.x[j] - s.x[i]).norm();
    if (a != b && overlap > 0) pair_force[std::minmax(a, b)] += 1e5 * overlap;
  }
  std::vector<analysis::StapleContact> contacts;
  for (const auto& [pair, force] : pair_force) contacts.push_back({pair.first, pair.second, force});
  return contacts;
}

/// The packing, made once: its orientations come from Eigen's Quat::UnitRandom (std::rand), so
/// a second one would differ from the first.
const SceneSpec& packing_scene() {
  static const SceneSpec scene = bench::staple_packing_scene();
  return scene;
}

const Pile& pile() {
  static const std::unique_ptr<Pile> p = [] {
    auto pile = std::make_unique<Pile>();
    const SceneSpec& scene = packing_scene();
    const ShapeSpec& staple = scene.shapes.at("staple");
    pile->built = build_scene(scene);
    pile->vertices = analysis::staple_vertices(pile->built.system);
    pile->bond_force = synthetic_bond_forces(pile->built.system);
    pile->contacts = synthetic_contacts(pile->built.system, staple.sphere_diameter);
    pile->pinball = 2 * staple.values.number("crown");
    return pile;
  }();
  return *p;
}

void BM_Entanglement(benchmark::State& state) {
  const Pile& p = pile();
  analysis::EntanglementResult result;
  for (auto _ : state) {
    result = analysis::entanglement(p.built.system, p.vertices, p.pinball);
    benchmark::DoNotOptimize(result.count.data());
  }
  state.counters["staples"] = double(p.vertices.size());
  state.counters["T_ave"] = result.mean;
  state.counters["entangled_pairs"] = double(result.pairs.size());
}

void BM_StapleForceStatistics(benchmark::State& state) {
  const Pile& p = pile();
  analysis::BurrFit fit;
  for (auto _ : state) {
    const std::vector<double> f = analysis::staple_forces(p.built.system, p.bond_force);
    const analysis::ForceDistribution d = analysis::force_distribution(f);
    fit = analysis::fit_burr(d.x);
    benchmark::DoNotOptimize(fit.parameters.alpha);
  }
  state.counters["burr_samples"] = double(fit.samples_used);
  state.counters["burr_converged"] = fit.converged;
}

void BM_ForceChains(benchmark::State& state) {
  const Pile& p = pile();
  const std::vector<double> f = analysis::staple_forces(p.built.system, p.bond_force);
  analysis::ForceChains chains;
  for (auto _ : state) {
    chains = analysis::force_chains(f, p.contacts);
    benchmark::DoNotOptimize(chains.staples.data());
  }
  state.counters["contacts"] = double(p.contacts.size());
  state.counters["chain_staples"] = double(chains.staples.size());
  state.counters["chains"] = double(chains.chains.size());
}

/// The packing as a run builds it, with its model, and a state file of it.
struct SavedPile {
  BuiltScene built;
  std::unique_ptr<Model> model;
  std::string state_path;
  double pinball = 0;
};

/// Each staple stretched about its centre by a strain drawn like synthetic_bond_forces' levels.
void stretch_staples(System& system) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> level(0.0, 1.0);
  for (const Particle& p : system.particles) {
    const double strain = 1e-4 * (level(rng) - 0.3);
    Vec3 centre = Vec3::Zero();
    for (int i = p.first_sphere; i < p.first_sphere + p.sphere_count; ++i) centre += system.spheres.x[i] / p.sphere_count;
    for (int i = p.first_sphere; i < p.first_sphere + p.sphere_count; ++i)
      system.spheres.x[i] = centre + (1 + strain) * (system.spheres.x[i] - centre);
  }
}

SavedPile& saved_pile() {
  static const std::unique_ptr<SavedPile> p = [] {
    auto pile = std::make_unique<SavedPile>();
    const SceneSpec& scene = packing_scene();
    pile->built = build_run_system(scene);
    stretch_staples(pile->built.system);
    pile->model = assemble_run_model(scene, pile->built.system);
    pile->state_path = "/tmp/tangle_bench_analysis.state";
    StateWriter out;
    write_spheres(out, pile->built.system);
    pile->model->write_state(out);
    out.write(pile->state_path);
    pile->pinball = 2 * scene.shapes.at("staple").values.number("crown");
    return pile;
  }();
  return *p;
}

void BM_StatePipeline(benchmark::State& state) {
  SavedPile& p = saved_pile();
  StateAnalysis a;
  for (auto _ : state) {
    read_saved_state(p.state_path, p.built.system, *p.model);
    a = analyse_state(p.built.system, *p.model, p.pinball);
    benchmark::DoNotOptimize(a.chains.staples.data());
  }
  state.counters["staples"] = double(a.staple_force.size());
  state.counters["T_ave"] = a.entanglement.mean;
  state.counters["chain_staples"] = double(a.chains.staples.size());
  state.counters["chains"] = double(a.chains.chains.size());
  state.counters["burr_converged"] = a.burr.converged;
}

BENCHMARK(BM_Entanglement)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StapleForceStatistics)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ForceChains)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StatePipeline)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
