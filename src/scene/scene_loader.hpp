#pragma once
// Loading a scene file: TOML -> validated SceneSpec (src/scene/scene.hpp), checked against the
// key schema (src/scene/schema.hpp) before any work is done.
#include <string>
#include <vector>

#include "src/scene/scene.hpp"

namespace tangle {

/// Reads, overrides, validates and resolves a scene file. `overrides` are `KEY=VALUE` strings
/// (from `--set`): KEY is a key path (`shapes.staple.theta`, `particles[0].position`), VALUE a
/// TOML value or a bare word (taken as a string); they replace or add keys before validation.
/// Throws InputError with one line per problem, each `FILE:LINE:COL: key 'KEY' = VALUE: what
/// is wrong [unit]` (`--set: key ...` for a bad override).
SceneSpec load_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});

/// As load_scene_file, for scene text; `source_name` names it in messages and SceneSpec::source.
SceneSpec load_scene_text(const std::string& text, const std::string& source_name,
                          const std::vector<std::string>& overrides = {});

}  // namespace tangle
