#include "models/damping.hpp"

#include <cmath>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle {

double damping_ratio_from_restitution(double e) {
  if (!(e >= 0 && e <= 1)) throw InputError("contact restitution must lie in [0, 1], got " + number_text(e));
  if (e == 0) return 1;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

double normal_damping_coefficient(const NormalLaw& law, double beta, double delta, double d_eff, double m_eff) {
  if (delta <= 0 || beta == 0) return 0;
  return law.kind->damping(law.K_n, beta, delta, d_eff, m_eff);
}

}  // namespace tangle
