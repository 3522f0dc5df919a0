#pragma once
// The whole content of a file, for tests that check what a run or a writer left on disk.
#include <fstream>
#include <iterator>
#include <string>

namespace tangle::test {

/// The bytes of the file at `path` (empty when it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace tangle::test
