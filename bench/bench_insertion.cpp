// Benchmark of random sequential insertion: 2000 paper staples (theta = 90 deg, 55 spheres
// each) into the reference study's 100 x 42 x 35 mm box, the bundle test's pile filled
// directly, with the packing fraction of the placed staples.
#include <benchmark/benchmark.h>

#include "protocols/scene.hpp"
#include "src/build/builder.hpp"
#include "src/build/insertion.hpp"

namespace tangle {
namespace {

/// A scene with the paper staple (the shape keys' defaults) and its steel; the one particle
/// the loader asks for is replaced by the inserted ones.
SceneSpec paper_staple_scene() {
  return load_scene_text(
      "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
      "[shapes.staple]\nkind = \"staple\"\ntheta = 90.0\n[solver]\nduration = 1e-3\n"
      "[[particles]]\nshape = \"staple\"\n",
      "<insertion>");
}

void BM_InsertStaplesInBox(benchmark::State& state) {
  SceneSpec scene = paper_staple_scene();
  InsertionOptions options;
  options.region = Box{Vec3::Zero(), Vec3(100e-3, 42e-3, 35e-3)};
  options.count = static_cast<int>(state.range(0));
  options.seed = 2024;
  for (auto _ : state) {
    scene.particles = insert_particles(scene.shapes.at("staple"), options);
    benchmark::DoNotOptimize(scene.particles.data());
  }
  const BuiltScene built = build_scene(scene);
  state.counters["staples"] = double(scene.particles.size());
  state.counters["spheres"] = double(built.system.spheres.size());
  state.counters["packing_fraction"] = packing_fraction(built.system, scene, options.region);
  state.counters["pile_height_mm"] = 1e3 * pile_height(built.system.spheres, options.region);
}

BENCHMARK(BM_InsertStaplesInBox)->Arg(2000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace tangle

BENCHMARK_MAIN();
