#pragma once
// PNG plots of CSV columns, drawn by matplotlib through the Python interpreter found at
// configure time (the plot script is compiled into the binary).
#include <string>
#include <vector>

namespace tangle {

struct PlotRequest {
  std::string csv_path, png_path;
  std::string x_column;
  std::vector<std::string> y_columns;
  std::string title, x_label, y_label;
  bool markers = false;  ///< a marker at every point
  bool points = false;   ///< markers only, no connecting lines (scattered runs)
  bool log_x = false, log_y = false;  ///< logarithmic axes (points <= 0 are left out)
};

/// Draws the plot. Returns an empty string on success, otherwise why it was not drawn
/// (no matplotlib, script failure); a missing plot never fails a run.
std::string draw_plot(const PlotRequest& request);

}  // namespace tangle
