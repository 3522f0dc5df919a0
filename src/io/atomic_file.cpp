#include "src/io/atomic_file.hpp"

#include <filesystem>
#include <fstream>

#include "src/core/errors.hpp"

namespace tangle {

void ensure_directory(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw InputError("cannot create output folder '" + path + "': " + ec.message());
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InvariantError("cannot write '" + tmp + "'");
    out << text;
    out.flush();
    if (!out) throw InvariantError("write to '" + tmp + "' failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InvariantError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

}  // namespace tangle
