// Hertz: E = (2/5) K_n delta^(5/2) / sqrt(d_eff), F_n = K_n delta^(3/2) / sqrt(d_eff) (C2 at
// first touch). LAMMPS `pair granular hertz` writes F = k_n sqrt(R_eff) delta^(3/2) with
// R_eff = d_eff / 4, so k_n = K_n / sqrt(R_eff d_eff) = 2 K_n / d_eff; `fix wall/gran` takes
// R_eff = r for a wall, i.e. d_eff = 2 d, as here. Damping (Tsuji et al. 1992, LAMMPS `damping
// coeff_restitution` for non-Hooke laws): c_n = 2 sqrt(5/6) beta sqrt(m_eff S_n), S_n = dF_n/ddelta.
#include <cmath>

#include "models/contact_normal.hpp"

namespace tangle {

NormalLawKind hertz_law() {
  NormalLawKind k;
  k.name = "hertz";
  k.formula = "F = K_n delta^(3/2) / sqrt(d_eff)";
  k.energy = [](double K_n, double delta, double d_eff) { return 0.4 * K_n * delta * delta * std::sqrt(delta / d_eff); };
  k.force = [](double K_n, double delta, double d_eff) { return K_n * delta * std::sqrt(delta / d_eff); };
  k.stiffness = [](double K_n, double delta, double d_eff) { return 1.5 * K_n * std::sqrt(delta / d_eff); };
  k.damping = [](double K_n, double beta, double delta, double d_eff, double m_eff) {
    return 2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(m_eff * (1.5 * K_n * std::sqrt(delta / d_eff)));
  };
  return k;
}

}  // namespace tangle
