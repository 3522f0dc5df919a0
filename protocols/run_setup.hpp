#pragma once
// What every run shares (docs/design.md §8.2): the output folder and log, the built system, the
// model and the solution path with the scene's prescribed groups: the explicit solver
// (solver.kind = "explicit") or the quasi-static one ("quasistatic"; exactly one of the two is
// set, the quasi-static one driven by the protocol's load parameter).
#include <memory>
#include <optional>
#include <string>

#include "models/model.hpp"
#include "protocols/protocol.hpp"
#include "protocols/run.hpp"
#include "solvers/explicit_solver.hpp"
#include "solvers/quasistatic_solver.hpp"
#include "src/build/builder.hpp"
#include "src/io/run_log.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

struct RunSetup {
  const SceneSpec& scene;
  const Protocol& protocol;
  std::optional<LoadParameter> load;  ///< the protocol's load parameter, if it has one
  std::string out_dir;
  RunLog log;
  BuiltScene built;
  std::unique_ptr<Model> model;
  std::unique_ptr<ExplicitSolver> solver;            ///< explicit path, or null
  std::unique_ptr<QuasiStaticSolver> quasistatic;    ///< quasi-static path, or null
  double wall_start = 0;
  RunStart start;  ///< how the run starts (a state to resume or continue from)

  /// Prepares out_dir (protocols/run.hpp RunStart), opens OUT/run.log (appended to when
  /// resuming), writes OUT/scene.resolved.toml, builds the scene, applies mass scaling,
  /// assembles the model and the solver of solver.kind; logs each step.
  RunSetup(const SceneSpec& scene, const std::string& out_dir, const RunStart& start = {});
  bool resuming() const { return start.folder == OutputFolder::Resume; }

  std::string path(const std::string& file) const { return out_dir + "/" + file; }
  /// Always-on checks after a stretch of steps: a finite state, and no contact overlap beyond
  /// solver.max_overlap of the smallest sphere diameter (the path's largest overlap [m]).
  /// Throws InvariantError naming `where`.
  void check_health(const std::string& where, double max_overlap) const;
  /// The same on the explicit path, with the overlap of its last force evaluation.
  void check_health(const std::string& where) const { check_health(where, solver->last_stats().max_overlap); }
  /// Draws a plot, logging a warning (not failing) when it cannot be drawn.
  void plot(const std::string& csv, const std::string& png, const std::string& x, const std::string& y,
            const std::string& title, const std::string& x_label, const std::string& y_label);
};

}  // namespace tangle
