#pragma once
// Normal contact between two spheres (DESIGN 3.2), and the normal law shared with walls/rods.
//
// Convention. Overlap delta = r_a + r_b - |x_b - x_a| [m], effective diameter
// d_eff = 2 d_a d_b / (d_a + d_b) [m] (= d for equal spheres, -> 2d for a sphere on a plane).
//   Hertz: E = (2/5) K_n delta^(5/2) / sqrt(d_eff),  F_n = K_n delta^(3/2) / sqrt(d_eff)
//   Hooke: E = 1/2 K_n delta^2,                       F_n = K_n delta
// with K_n [N/m]; E = F_n = 0 for delta <= 0 (Hertz is C2 at first touch, Hooke C1).
// Mapping to LAMMPS `pair granular`:
//   hertz: F = k_n sqrt(R_eff) delta^(3/2) with R_eff = r_a r_b / (r_a + r_b) = d_eff / 4, so
//          k_n = K_n / sqrt(R_eff d_eff) = 2 K_n / d_eff   [force/area units];
//   hooke: F = k_n delta, so k_n = K_n.
// (For a wall, LAMMPS `fix wall/gran` uses R_eff = r, i.e. d_eff = 2d, as here.)
#include "src/core/types.hpp"

namespace tangle {

/// Force-overlap law of a contact: Hertz or Hooke with stiffness K_n [N/m].
struct NormalLaw {
  enum class Kind { Hertz, Hooke } kind = Kind::Hertz;
  double K_n = 1e5;  ///< [N/m]

  /// Energy E(delta) [J]; 0 for delta <= 0.
  double energy(double delta, double d_eff) const;
  /// Normal force F_n = dE/ddelta [N] (repulsive, >= 0); 0 for delta <= 0.
  double force(double delta, double d_eff) const;
  /// Contact stiffness dF_n/ddelta [N/m]; 0 for delta <= 0.
  double stiffness(double delta, double d_eff) const;
};

/// Effective diameter 2 d_a d_b / (d_a + d_b) [m] of two spheres of radii r_a, r_b.
inline double effective_diameter(double r_a, double r_b) { return 4 * r_a * r_b / (r_a + r_b); }

/// Overlap delta = r_a + r_b - |x_b - x_a| [m] (negative when apart).
double sphere_overlap(const Vec3& xa, double ra, const Vec3& xb, double rb);

/// Sphere-sphere normal energy E(delta) [J].
double contact_normal_energy(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb);

/// Gradient [dE/dx_a, dE/dtheta_a, dE/dx_b, dE/dtheta_b] [N, N m] (rotation parts are zero):
/// dE/dx_b = -F_n n, n = (x_b - x_a)/|x_b - x_a|.
Vec12 contact_normal_gradient(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb);

/// Hessian: translation blocks +-[F_n' n n^T - F_n/r (I - n n^T)] [N/m], rotation blocks zero.
Mat12 contact_normal_hessian(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb);

/// The 3x3 block H_bb = d^2E/dx_b^2 = F_n' n n^T - (F_n / r)(I - n n^T) [N/m] (H_aa = H_bb,
/// H_ab = H_ba = -H_bb); zero when apart.
Mat3 contact_normal_block(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb);

}  // namespace tangle

namespace tangle {
using Mat6 = Eigen::Matrix<double, 6, 6>;
}  // namespace tangle
