#pragma once
// Loading a scene: TOML -> validated SceneSpec (src/scene/scene.hpp), checked against a schema
// (src/scene/schema.hpp) before any work is done. The loader knows no section beyond those the
// scene layer owns: every other section is validated against its declared keys and handed on as
// ValueTables. protocols/scene.hpp loads against the composed schema of the whole program.
#include <cstdint>
#include <string>
#include <vector>

#include "src/scene/scene.hpp"
#include "src/scene/schema.hpp"

namespace tangle {

/// Reads, overrides, validates and resolves scene text. `overrides` are `KEY=VALUE` strings
/// (from `--set`): KEY is a key path (`shapes.staple.theta`, `particles[0].position`), VALUE a
/// TOML value or a bare word (taken as a string); they replace or add keys before validation.
/// Throws InputError with one line per problem, each `FILE:LINE:COL: key 'KEY' = VALUE: what
/// is wrong [unit]` (`--set: key ...` for a bad override). `source_name` names the text in
/// messages and SceneSpec::source.
SceneSpec parse_scene_text(const std::string& text, const std::string& source_name, const schema::Schema& schema,
                           const std::vector<std::string>& overrides = {});

/// As parse_scene_text, for a scene file.
/// The largest scene file read [bytes].
constexpr std::uintmax_t kLargestSceneFile = std::uintmax_t(4) << 20;

SceneSpec parse_scene_file(const std::string& path, const schema::Schema& schema,
                           const std::vector<std::string>& overrides = {});

}  // namespace tangle
