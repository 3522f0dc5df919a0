// Hooke: E = 1/2 K_n delta^2, F_n = K_n delta (C1 at first touch); LAMMPS `pair granular
// hooke` has k_n = K_n. Damping of the linear oscillator: c_n = 2 beta sqrt(m_eff K_n).
#include <cmath>

#include "models/contact_normal.hpp"

namespace tangle {

NormalLawKind hooke_law() {
  NormalLawKind k;
  k.name = "hooke";
  k.formula = "F = K_n delta";
  k.energy = [](double K_n, double delta, double) { return 0.5 * K_n * delta * delta; };
  k.force = [](double K_n, double delta, double) { return K_n * delta; };
  k.stiffness = [](double K_n, double, double) { return K_n; };
  k.damping = [](double K_n, double beta, double, double, double m_eff) { return 2 * beta * std::sqrt(m_eff * K_n); };
  return k;
}

}  // namespace tangle
