#include "src/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "src/core/errors.hpp"

namespace tangle {

void ensure_directory(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw InputError("cannot create output folder '" + path + "': " + ec.message());
}

namespace {

/// The reason of the last failed system call ("No space left on device").
std::string system_reason() { return errno != 0 ? std::strerror(errno) : "unknown reason"; }

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::error_code ignored;
  errno = 0;
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw InvariantError("cannot write '" + tmp + "': " + system_reason());
  out << text;
  out.close();  // flushes: a full disk shows here
  if (!out) {
    const std::string reason = system_reason();
    std::filesystem::remove(tmp, ignored);
    throw InvariantError("writing '" + tmp + "' failed: " + reason + " (the file is not replaced)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ignored);
    throw InvariantError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
  }
}

}  // namespace tangle
