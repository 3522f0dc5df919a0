#include "src/io/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

namespace tangle {

const char* plot_script_text();  // generated from scripts/plot_csv.py

std::string draw_plot(const PlotRequest& r) {
  const std::string python = TANGLE_PLOT_PYTHON;
  if (python.empty()) return "no python3 with matplotlib was found when tangle was configured";
  std::string y;
  for (const std::string& c : r.y_columns) y += (y.empty() ? "" : ",") + c;
  std::vector<std::string> args = {python, "-c", plot_script_text(), r.csv_path, r.png_path, r.x_column,
                                   y, r.title, r.x_label, r.y_label};
  if (r.markers) args.push_back("--markers");
  if (r.points) args.push_back("--points");
  if (r.log_x) args.push_back("--logx");
  if (r.log_y) args.push_back("--logy");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return "cannot start the plotting process";
  if (pid == 0) {
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "the plot script failed for " + r.csv_path + " (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  if (!std::filesystem::exists(r.png_path)) return "the plot script wrote no " + r.png_path;
  return "";
}

}  // namespace tangle
