#pragma once
// Normal contact between two spheres (docs/design.md §3.2), and the normal laws shared with the
// boundaries.
//
// Convention. Overlap delta = r_a + r_b - |x_b - x_a| [m], effective diameter
// d_eff = 2 d_a d_b / (d_a + d_b) [m] (= d for equal spheres, -> 2d for a sphere on a plane).
// A law gives the energy E(delta), the force F_n = dE/ddelta and the stiffness dF_n/ddelta
// for delta > 0 (all zero for delta <= 0), and its normal damping coefficient (explicit path).
// The laws are a table (normal_laws()): a new law is one file in models/normal_laws/ and one
// row of the table in contact_normal.cpp.
#include <string>
#include <vector>

#include "src/core/types.hpp"

namespace tangle {

/// One normal law: its name in the scene (contact.law) and its functions of the overlap, each
/// for delta > 0 and stiffness K_n [N/m].
struct NormalLawKind {
  std::string name;
  std::string formula;  ///< the force law in words, for the key reference
  double (*energy)(double K_n, double delta, double d_eff) = nullptr;     ///< [J]
  double (*force)(double K_n, double delta, double d_eff) = nullptr;      ///< [N]
  double (*stiffness)(double K_n, double delta, double d_eff) = nullptr;  ///< [N/m]
  /// Normal damping coefficient c_n [N s/m] for damping ratio beta and effective mass m_eff.
  double (*damping)(double K_n, double beta, double delta, double d_eff, double m_eff) = nullptr;
};

/// The table of normal laws.
const std::vector<NormalLawKind>& normal_laws();
/// The names of the table's laws, in order.
std::vector<std::string> normal_law_names();

/// A normal law with its stiffness K_n [N/m].
struct NormalLaw {
  const NormalLawKind* kind = nullptr;
  double K_n = 0;  ///< [N/m]

  /// Energy E(delta) [J]; 0 for delta <= 0.
  double energy(double delta, double d_eff) const { return delta <= 0 ? 0 : kind->energy(K_n, delta, d_eff); }
  /// Normal force F_n = dE/ddelta [N] (repulsive, >= 0); 0 for delta <= 0.
  double force(double delta, double d_eff) const { return delta <= 0 ? 0 : kind->force(K_n, delta, d_eff); }
  /// Contact stiffness dF_n/ddelta [N/m]; 0 for delta <= 0.
  double stiffness(double delta, double d_eff) const { return delta <= 0 ? 0 : kind->stiffness(K_n, delta, d_eff); }
};

/// The law of that name with stiffness K_n; InvariantError for a name not in the table (the
/// schema lets no other reach here).
NormalLaw normal_law(const std::string& name, double K_n);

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
