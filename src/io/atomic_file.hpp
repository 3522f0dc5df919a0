#pragma once
#include <string>

namespace tangle {
/// Writes text to path atomically: a temporary file in the same folder, then rename.
/// Readers see either the old file or the whole new one, never a partial write.
void write_file_atomically(const std::string& path, const std::string& text);
/// Creates the folder and its parents if missing.
void ensure_directory(const std::string& path);
}  // namespace tangle
