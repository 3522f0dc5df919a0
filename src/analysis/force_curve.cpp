#include "src/analysis/force_curve.hpp"

#include <algorithm>

#include "src/core/errors.hpp"

namespace tangle {

CurveSummary summarize_curve(const std::vector<double>& u, const std::vector<double>& force, double drop_fraction,
                             double noise_fraction) {
  TANGLE_CHECK(u.size() == force.size(), "curve abscissa and ordinate differ in length");
  TANGLE_CHECK(drop_fraction > 0 && drop_fraction < 1, "snap drop fraction must be in (0, 1)");
  CurveSummary out;
  if (u.empty()) return out;
  out.u_max = u[0];
  out.force_max = force[0];
  // State: climbing towards a peak, or falling after a confirmed drop (tracking its bottom).
  double peak = force[0], u_peak = u[0];
  bool falling = false;
  Snap current;
  for (std::size_t k = 1; k < u.size(); ++k) {
    const double f = force[k];
    if (f > out.force_max) {
      out.force_max = f;
      out.u_max = u[k];
    }
    if (falling) {
      if (f < current.force_after) {
        current.force_after = f;
        current.u_after = u[k];
      } else if (f > current.force_after + drop_fraction * current.force_peak) {
        out.snaps.push_back(current);  // climbing again: the drop is over
        falling = false;
        peak = f;
        u_peak = u[k];
      }
      continue;
    }
    if (f >= peak) {
      peak = f;
      u_peak = u[k];
    } else if (f < (1 - drop_fraction) * peak) {
      falling = true;
      current = {u_peak, peak, u[k], f};
    }
  }
  if (falling) out.snaps.push_back(current);
  out.snaps.erase(std::remove_if(out.snaps.begin(), out.snaps.end(),
                                 [&](const Snap& snap) { return !(snap.force_peak > noise_fraction * out.force_max); }),
                  out.snaps.end());
  return out;
}

}  // namespace tangle
