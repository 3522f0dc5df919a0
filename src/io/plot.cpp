#include "src/io/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "src/io/process.hpp"

namespace tangle {

const char* plot_script_text();    // generated from scripts/plot_csv.py
const char* render_script_text();  // generated from scripts/render_snapshot.py

namespace {

/// Runs an embedded matplotlib script on input with the given arguments, its console the
/// caller's. Returns an empty string once it has written png, otherwise why not.
std::string run_script(const std::string& kind, const char* script, const std::string& input, const std::string& png,
                       const std::vector<std::string>& arguments) {
  const std::string python = TANGLE_PLOT_PYTHON;
  if (python.empty()) return "no python3 with matplotlib was found when tangle was configured";
  std::vector<std::string> args = {python, "-c", script};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return "cannot start the " + kind + " process";
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "the " + kind + " script failed for " + input + " (exit " + std::to_string(exit_code_of(status)) + ")";
  if (!std::filesystem::exists(png)) return "the " + kind + " script wrote no " + png;
  return "";
}

}  // namespace

std::string draw_plot(const PlotRequest& r) {
  std::string y;
  for (const std::string& c : r.y_columns) y += (y.empty() ? "" : ",") + c;
  std::vector<std::string> args = {r.csv_path, r.png_path, r.x_column, y, r.title, r.x_label, r.y_label};
  if (r.markers) args.push_back("--markers");
  if (r.points) args.push_back("--points");
  if (r.log_x) args.push_back("--logx");
  if (r.log_y) args.push_back("--logy");
  if (!r.failed_cell.empty()) args.insert(args.end(), {"--failed", r.failed_cell});
  return run_script("plot", plot_script_text(), r.csv_path, r.png_path, args);
}

void draw_plot_logged(const PlotRequest& request, RunLog& log) {
  const std::string problem = draw_plot(request);
  if (problem.empty()) log.info("plot: " + request.png_path);
  else log.warn("plot " + request.png_path + " not drawn: " + problem);
}

std::string render_snapshot(const RenderRequest& r) {
  std::vector<std::string> args = {r.spheres_vtp, r.png_path, r.title, "--max-spheres", std::to_string(r.max_spheres)};
  if (!r.boundaries_vtp.empty()) args.insert(args.end(), {"--boundaries", r.boundaries_vtp});
  return run_script("render", render_script_text(), r.spheres_vtp, r.png_path, args);
}

}  // namespace tangle
