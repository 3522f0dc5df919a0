#pragma once
// Normal viscous contact damping (explicit path only; dissipative, not a potential).
// Force on b: F_d = -c_n v_n n with v_n = (v_b - v_a).n the normal approach rate (on a: -F_d).
// From the coefficient of restitution e, beta = -ln e / sqrt(pi^2 + ln^2 e) (beta = 1 at e = 0):
//   Hooke (linear oscillator):  c_n = 2 beta sqrt(m_eff K_n)
//   Hertz (Tsuji et al. 1992, LAMMPS `damping coeff_restitution` for non-Hooke laws):
//           c_n = 2 sqrt(5/6) beta sqrt(m_eff S_n),  S_n = dF_n/ddelta = 3/2 K_n sqrt(delta/d_eff)
// (LAMMPS writes the Hertz case as 2 sqrt(5/6) beta (R_eff delta)^(1/4) sqrt(3/2 k_n m_eff),
// identical with k_n = K_n / sqrt(R_eff d_eff)). m_eff = m_a m_b / (m_a + m_b); for a wall or
// rod m_eff = m.
#include "models/contact_normal.hpp"

namespace tangle {

/// beta(e) = -ln e / sqrt(pi^2 + ln^2 e) [-] for 0 <= e <= 1.
double damping_ratio_from_restitution(double e);

/// Damping coefficient c_n [N s/m] of the contact at overlap delta (0 when apart).
double normal_damping_coefficient(const NormalLaw& law, double beta, double delta, double d_eff, double m_eff);

/// Damping force on sphere b [N]: -c_n ((v_b - v_a).n) n.
inline Vec3 normal_damping_force(double c_n, const Vec3& n, const Vec3& v_rel) { return -c_n * n.dot(v_rel) * n; }

}  // namespace tangle
