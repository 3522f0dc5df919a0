#pragma once
// Normal viscous contact damping (explicit path only; dissipative, not a potential;
// docs/design.md §3.2). Force on b: F_d = -c_n v_n n with v_n = (v_b - v_a).n the normal
// approach rate (on a: -F_d). The damping ratio follows from the coefficient of restitution e,
// beta = -ln e / sqrt(pi^2 + ln^2 e) (beta = 1 at e = 0); the coefficient c_n(beta) is the
// normal law's own (models/normal_laws/). m_eff = m_a m_b / (m_a + m_b); for a wall or rod m_eff = m.
#include "models/contact_normal.hpp"

namespace tangle {

/// beta(e) = -ln e / sqrt(pi^2 + ln^2 e) [-] for 0 <= e <= 1.
double damping_ratio_from_restitution(double e);

/// Damping coefficient c_n [N s/m] of the contact at overlap delta (0 when apart).
double normal_damping_coefficient(const NormalLaw& law, double beta, double delta, double d_eff, double m_eff);

/// Damping force on sphere b [N]: -c_n ((v_b - v_a).n) n.
inline Vec3 normal_damping_force(double c_n, const Vec3& n, const Vec3& v_rel) { return -c_n * n.dot(v_rel) * n; }

}  // namespace tangle
