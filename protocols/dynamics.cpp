// The run without a protocol (docs/design.md §4): explicit dynamics of the scene's particles,
// groups, boundaries and gravity over solver.duration, recording the kinetic energy, the
// contacts and the reaction of every prescribed group.
#include <cmath>

#include "protocols/protocol.hpp"
#include "protocols/run_setup.hpp"
#include "src/core/text.hpp"
#include "src/io/csv.hpp"
#include "src/io/vtk.hpp"

namespace tangle {
namespace {

/// Rows of dynamics.csv over the run.
constexpr int kRows = 200;

class Dynamics : public Protocol {
 public:
  std::string section() const override { return ""; }
  void add_keys(schema::Schema&) const override {}

  void place(SceneSpec& scene) const override {
    SceneProblems problems;
    if (scene.particles.empty()) problems.add(scene, "particles", "the scene places no [[particles]]");
    const ValueTable& solver = *scene.table("solver");
    if (solver.text("kind") == "quasistatic")
      problems.add(scene, "solver.kind",
                   "the quasi-static path steps a protocol's load parameter: the scene needs a protocol such as "
                   "[pair_test]");
    else if (!(solver.number("duration") > 0))
      problems.add(scene, "solver.duration", "a scene without a protocol needs a simulated time > 0", "s",
                   number_text(solver.number("duration")));
    problems.throw_if_any();
  }

  RunExtent extent(const SceneSpec& scene) const override {
    return {scene.table("solver")->number("duration"), 0, "solver.duration"};
  }

  std::optional<LoadParameter> load(const SceneSpec&) const override { return std::nullopt; }

  int run(RunSetup& run) const override {
    const SceneSpec& scene = run.scene;
    ExplicitSolver& solver = *run.solver;
    System& sys = run.built.system;
    const double duration = scene.table("solver")->number("duration");
    std::vector<std::string> columns = {"time_s", "kinetic_energy_J", "active_contacts", "max_overlap_m"};
    for (const GroupSpec& g : scene.groups)
      for (const char* axis : {"x", "y", "z"}) columns.push_back(g.name + "_reaction_" + axis + "_N");
    CsvTable series(run.path("dynamics.csv"), columns);
    VtkSeries snapshots(run.out_dir, "state");
    // The duration in whole steps (at least one), recorded in up to kRows rows.
    const long total_steps = std::max(1L, std::lround(duration / solver.time_step()));
    const int rows = static_cast<int>(std::min<long>(kRows, total_steps));
    const int snapshot_every = scene.output.snapshots > 0 ? std::max(1, rows / scene.output.snapshots) : 0;
    run.log.info("dynamics: " + std::to_string(total_steps) + " steps of " + number_text(solver.time_step()) +
                 " s over " + number_text(total_steps * solver.time_step()) + " s (solver.duration = " +
                 number_text(duration) + " s)");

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
        const long row_end = total_steps * row / rows;
        while (solver.steps() < row_end) solver.step();
        run.check_health("t = " + number_text(solver.time()) + " s");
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

  std::vector<std::pair<std::string, std::string>> sweep_aliases(const SceneSpec&) const override { return {}; }
  SweepSummary sweep_summary() const override { return {}; }
};

}  // namespace

const Protocol& dynamics_protocol() {
  static const Dynamics protocol;
  return protocol;
}

}  // namespace tangle
