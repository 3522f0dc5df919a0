// A scene without a protocol: explicit dynamics over solver.duration, recording the energy
// and the reaction of every prescribed group.
#include <cmath>

#include "src/app/run_setup.hpp"
#include "src/io/csv.hpp"
#include "src/io/vtk.hpp"

namespace tangle {

int run_dynamics(RunSetup& run) {
  const SceneSpec& scene = run.scene;
  ExplicitSolver& solver = *run.solver;
  System& sys = run.built.system;
  std::vector<std::string> columns = {"time_s", "kinetic_energy_J", "active_contacts", "max_overlap_m"};
  for (const GroupSpec& g : scene.groups)
    for (const char* axis : {"x", "y", "z"}) columns.push_back(g.name + "_reaction_" + axis + "_N");
  CsvTable series(run.path("dynamics.csv"), columns);
  VtkSeries snapshots(run.out_dir, "state");
  const int rows = 200;
  const long steps_per_row = std::max(1L, std::lround(scene.solver.duration / rows / solver.time_step()));
  const long total_steps = steps_per_row * rows;
  const int snapshot_every = scene.output.snapshots > 0 ? std::max(1, rows / scene.output.snapshots) : 0;
  run.log.info("dynamics: " + std::to_string(total_steps) + " steps over " + std::to_string(scene.solver.duration) + " s");

  auto record = [&](int row) {
    std::vector<double> values = {solver.time(), solver.kinetic_energy(), double(solver.last_stats().active_contacts),
                                  solver.last_stats().max_overlap};
    for (const GroupSpec& g : scene.groups) {
      const Vec3 r = solver.reaction(g.name);
      values.insert(values.end(), {r.x(), r.y(), r.z()});
    }
    series.add_row(values);
    if (scene.output.vtk && snapshot_every > 0 && (row % snapshot_every == 0 || row == rows))
      snapshots.add(solver.time(), sys, solver.forces());
  };
  Progress progress(run.log, "dynamics", double(total_steps));
  try {
    record(0);
    for (int row = 1; row <= rows; ++row) {
      for (long k = 0; k < steps_per_row; ++k) solver.step();
      run.check_health("t = " + std::to_string(solver.time()) + " s");
      record(row);
      progress.update(double(solver.steps()));
    }
  } catch (...) {
    series.flush();
    throw;
  }
  series.flush();
  run.plot("dynamics.csv", "kinetic_energy.png", "time_s", "kinetic_energy_J", "Kinetic energy: " + scene.name,
           "t [s]", "kinetic energy [J]");
  run.log.info(std::to_string(solver.steps()) + " steps in " + format_duration(wall_seconds() - run.wall_start) +
               "; outputs in " + run.out_dir);
  return 0;
}

}  // namespace tangle
