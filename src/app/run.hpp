#pragma once
// Running a validated scene: the entry point `tangle run` dispatches to.
#include <string>

#include "src/scene/scene.hpp"

namespace tangle {

/// Runs the scene and writes its results under out_dir. Returns the process exit code
/// (0 on success). Throws InputError for a scene it cannot run as asked, any other
/// exception for a failed run.
int run_job(const SceneSpec& scene, const std::string& out_dir);

}  // namespace tangle
