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
  bool markers = false;
};

/// Draws the plot. Returns an empty string on success, otherwise why it was not drawn
/// (no matplotlib, script failure); a missing plot never fails a run.
std::string draw_plot(const PlotRequest& request);

}  // namespace tangle
