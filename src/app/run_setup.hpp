#pragma once
// What every run shares: the output folder and log, the built system, the model and the
// explicit solver with the scene's prescribed groups.
#include <memory>
#include <string>

#include "models/model.hpp"
#include "solvers/explicit_solver.hpp"
#include "src/core/builder.hpp"
#include "src/io/run_log.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

struct RunSetup {
  const SceneSpec& scene;
  std::string out_dir;
  RunLog log;
  BuiltScene built;
  std::unique_ptr<Model> model;
  std::unique_ptr<ExplicitSolver> solver;
  double wall_start = 0;

  /// Creates out_dir, opens OUT/run.log, writes OUT/scene.resolved.toml, builds the scene,
  /// applies mass scaling, assembles the model and the solver; logs each step.
  RunSetup(const SceneSpec& scene, const std::string& out_dir);

  std::string path(const std::string& file) const { return out_dir + "/" + file; }
  /// Always-on checks after a stretch of steps: a finite state, and no contact overlap beyond
  /// solver.max_overlap of the smallest sphere diameter. Throws InvariantError naming `where`.
  void check_health(const std::string& where) const;
  /// Draws a plot, logging a warning (not failing) when it cannot be drawn.
  void plot(const std::string& csv, const std::string& png, const std::string& x, const std::string& y,
            const std::string& title, const std::string& x_label, const std::string& y_label);
};

/// The pair-strength protocol (DESIGN 4.1) on the explicit path. Returns the exit code.
int run_pair_test(RunSetup& run);
/// A scene without a protocol: explicit dynamics for solver.duration. Returns the exit code.
int run_dynamics(RunSetup& run);

}  // namespace tangle
