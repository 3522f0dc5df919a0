#pragma once
// The scenes of the whole program: the schema composed of every layer's keys, and loading a
// scene against it, the protocol's checks and placement included, so that a loaded scene is
// complete (its particles placed) and every input check `tangle run` makes has been made.
#include <string>
#include <vector>

#include "src/scene/scene.hpp"
#include "src/scene/schema.hpp"

namespace tangle {

/// Every key a scene may hold: the scene layer's, the model's, the solvers' and each protocol's.
const schema::Schema& scene_schema();

/// Loads, validates and completes a scene file (parse_scene_file against scene_schema(), then
/// the protocol's checks and placement, the model's and the solution path's checks). Throws
/// InputError naming the key.
SceneSpec load_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});
/// As load_scene_file, for scene text named `source_name`.
SceneSpec load_scene_text(const std::string& text, const std::string& source_name,
                          const std::vector<std::string>& overrides = {});

}  // namespace tangle
