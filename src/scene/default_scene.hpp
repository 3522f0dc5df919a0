#pragma once
namespace tangle {
/// Text of the scene `tangle run` uses when no scene file is given (configs/default.toml).
const char* default_scene_text();
}  // namespace tangle
