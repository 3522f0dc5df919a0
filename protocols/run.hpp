#pragma once
// Running a loaded scene (protocols/scene.hpp): the entry point of `tangle run` and `tangle check`,
// and the system and model a run builds, which `tangle analyze` reads a run's states into.
#include <memory>
#include <string>

#include "models/model.hpp"
#include "src/build/builder.hpp"
#include "src/io/output_folder.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

/// How a run starts: in a fresh output folder (or one cleaned first), or from a state file —
/// a checkpoint of this very run to resume, or a state of another run to continue from (a
/// poured pile pulled anew).
struct RunStart {
  OutputFolder folder = OutputFolder::Fresh;
  std::string state;  ///< state file to start from; empty: the protocol's own start
};

/// Runs the scene's protocol on its solution path and writes its results under out_dir.
/// Returns the process exit code (0 on success, kExitInterrupted when stopped by a signal
/// after writing a checkpoint). Throws InputError for a scene it cannot run as asked, any
/// other exception for a failed run.
int run_job(const SceneSpec& scene, const std::string& out_dir, const RunStart& start = {});

/// The scene's system as a run builds it: its particles, the masses scaled by solver.mass_scale.
BuiltScene build_run_system(const SceneSpec& scene);
/// The model a run assembles on that system (its terms, with the neighbour skin of [solver]).
std::unique_ptr<Model> assemble_run_model(const SceneSpec& scene, const System& system);

/// The explicit path's time step for the scene's system and model [s] (solver.time_step, or
/// solver.safety times the stable estimate).
double explicit_time_step(const SceneSpec& scene, BuiltScene& built, Model& model);

/// What `tangle check` reports of a scene it could build.
struct CheckedScene {
  std::size_t particles = 0, spheres = 0, bonds = 0, exclusions = 0;
  std::string terms;  ///< the model's terms, as the run log lists them
};

/// What `run_job` checks of a loaded scene (protocols/scene.hpp has made every check of its
/// keys, its protocol and its solution path's options) before its first step, without writing
/// anything: the scene is built and the model assembled. Throws InputError.
CheckedScene check_job(const SceneSpec& scene);

}  // namespace tangle
