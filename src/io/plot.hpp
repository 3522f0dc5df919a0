#pragma once
// PNG plots of CSV columns and pictures of VTK snapshots, drawn by matplotlib through the
// Python interpreter found at configure time (the scripts are compiled into the binary).
#include <cstddef>
#include <string>
#include <vector>

#include "src/io/run_log.hpp"

namespace tangle {

struct PlotRequest {
  std::string csv_path, png_path;
  std::string x_column;
  std::vector<std::string> y_columns;
  std::string title, x_label, y_label;
  bool markers = false;  ///< a marker at every point
  bool points = false;   ///< markers only, no connecting lines (scattered runs)
  bool log_x = false, log_y = false;  ///< logarithmic axes (points <= 0 are left out)
  /// A cell with this text is a failed point: marked on the x axis, not left out silently.
  std::string failed_cell{};
};

/// The cell text of a point whose run failed, in the tables the plots read.
inline constexpr const char* kFailedCell = "failed";

/// Draws the plot. Returns an empty string on success, otherwise why it was not drawn
/// (no matplotlib, script failure); a missing plot never fails a run.
std::string draw_plot(const PlotRequest& request);

/// Draws the plot and logs its file, or a warning saying why it was not drawn.
void draw_plot_logged(const PlotRequest& request, RunLog& log);

/// A picture of one snapshot: an oblique and a top view of its spheres, as discs of their
/// radius coloured by particle, and of its walls and rods.
struct RenderRequest {
  std::string spheres_vtp;     ///< a sphere snapshot (write_vtp, VtkSeries::add)
  std::string boundaries_vtp;  ///< its boundaries (write_boundaries_vtp); empty: none drawn
  std::string png_path;
  std::string title;
  std::size_t max_spheres = 250000;  ///< above this count an evenly spaced subset is drawn
};

/// Draws the picture. Returns an empty string on success, otherwise why it was not drawn
/// (no matplotlib, script failure); a missing picture never fails a run.
std::string render_snapshot(const RenderRequest& request);

}  // namespace tangle
