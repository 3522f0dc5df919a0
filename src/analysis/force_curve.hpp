#pragma once
// Reading a force-extension curve F(u): its maximum and its snaps (sudden drops).
#include <vector>

namespace tangle {

/// A snap: the force falls from a local peak by at least the drop fraction before it
/// climbs back above that peak.
struct Snap {
  double u_peak = 0, force_peak = 0;    ///< where the drop starts [m], [N]
  double u_after = 0, force_after = 0;  ///< lowest point of the drop [m], [N]
};

struct CurveSummary {
  double u_max = 0, force_max = 0;  ///< the maximum of F (the strength) [m], [N]
  std::vector<Snap> snaps;          ///< in order of u
};

/// Peaks below `noise_fraction` of the curve's maximum are not snaps (loading noise, the first
/// touches of a curve that climbs far higher).
CurveSummary summarize_curve(const std::vector<double>& u, const std::vector<double>& force,
                             double drop_fraction = 0.1, double noise_fraction = 0.05);

}  // namespace tangle
