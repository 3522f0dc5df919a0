#include "src/io/output_folder.hpp"

#include <filesystem>
#include <system_error>
#include <vector>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"

namespace tangle {
namespace fs = std::filesystem;

bool is_run_output(const std::string& name) {
  if (name == "run.log" || name == "scene.resolved.toml") return true;
  for (const char* ext : {".csv", ".png", ".vtp", ".pvd", ".state"})
    if (fs::path(name).extension() == ext) return true;
  return false;
}

void prepare_output_folder(const std::string& path, OutputFolder mode) {
  if (path.empty()) throw InputError("the output folder must not be empty (give --out DIR or output.directory)");
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw InputError("output folder " + path + ": exists and is not a folder");
  const bool has_run = fs::exists(fs::path(path) / "run.log", ec);
  if (mode == OutputFolder::Resume) {
    if (!has_run) throw InputError("output folder " + path + ": holds no run to resume (no run.log)");
    return;
  }
  if (has_run && mode == OutputFolder::Fresh)
    throw InputError("output folder " + path +
                     ": holds another run's outputs; choose another --out, add --clean to remove them, or "
                     "--resume it");
  if (has_run) {
    std::vector<fs::path> old;
    for (const fs::directory_entry& e : fs::directory_iterator(path, ec))
      if (e.is_regular_file() && is_run_output(e.path().filename().string())) old.push_back(e.path());
    for (const fs::path& p : old) fs::remove(p, ec);
  }
  ensure_directory(path);
}

}  // namespace tangle
