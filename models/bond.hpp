#pragma once
// Beam bond between two spheres (docs/design.md §3.1): corotational, frame-indifferent energy
//   d = x_j - x_i, r = |d|, n = d/r, a_i = R_i b_i / r0, a_j = -R_j b_j / r0,
//   psi = log(R_i^T R_j Q0^T)   (relative rotation vector, i's body frame),
//   E = 1/2 k_r (r - r0)^2 + 1/2 k_s r0^2 |n - (a_i + a_j)/2|^2
//     + 1/2 (psi - psi_p)^T K (psi - psi_p) + M_y |psi_p - psi_p,old|,
//   K = k_b1 e1 e1^T + k_b2 e2 e2^T + k_t t t^T.
// psi_p is the plastic bending rotation (in span{e1, e2}) of an elastic-perfectly-plastic
// hinge: given the committed psi_p,old it is return-mapped so that the bending moment
// m_b = K_b (psi - psi_p) satisfies |m_b| <= M_y (yield on the norm of the bending moment,
// associative flow); the last term is the plastic dissipation, so E is the incremental
// potential whose gradient is the return-mapped moment. M_y = inf (default): psi_p = psi_p,old
// and the last term vanishes. Stencil dofs [x_i, theta_i, x_j, theta_j].
#include <optional>

#include "models/rotation.hpp"
#include "src/build/bond_reference.hpp"
#include "src/core/state.hpp"

namespace tangle {

/// Axial (tensile > 0) force k_r (r - r0) [N] of the bond.
double bond_axial_force(const Bond& b, const Vec3& xi, const Vec3& xj);

/// Relative rotation vector psi = log(R_i^T R_j Q0^T), i's body frame [rad].
Vec3 bond_rotation(const Bond& b, const Quat& qi, const Quat& qj);

/// Return-mapped plastic bending rotation psi_p [rad] (i's body frame) from the committed
/// psi_p,old; = psi_p,old while |K_b (psi - psi_p,old)| <= M_y.
Vec3 bond_plastic_rotation(const Bond& b, const Quat& qi, const Quat& qj, const Vec3& psi_p_old);

/// Energy E [J] (formula in the file comment).
double bond_energy(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                   const Vec3& psi_p_old = Vec3::Zero());

/// Gradient [dE/dx_i, dE/dtheta_i, dE/dx_j, dE/dtheta_j] [N, N m]; force = -dE/dx, torque =
/// -dE/dtheta. If psi_p_new is given it receives the return-mapped plastic rotation.
Vec12 bond_gradient(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                    const Vec3& psi_p_old = Vec3::Zero(), Vec3* psi_p_new = nullptr);

/// Hessian d^2E (12 x 12, symmetric) [N/m, N, N m/rad]; consistent tangent when yielding.
Mat12 bond_hessian(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                   const Vec3& psi_p_old = Vec3::Zero());

/// kLanes consecutive elastic bonds (M_y = inf), the fields of Bond lane by lane, for the
/// explicit path's evaluation of several bonds at once (docs/design.md §5.9).
struct BondLanes {
  int i[kLanes], j[kLanes];
  Lanes r0, k_r, k_s, k_b1, k_b2, k_t;
  Vec3T<Lanes> b_i, b_j, e1, e2, t;
  QuatT<Lanes> Q0;
};

/// The lanes of bonds[0], ..., bonds[kLanes - 1]; nullopt if one of them can yield.
std::optional<BondLanes> bond_lanes(const Bond* bonds);

/// bond_gradient of the kLanes bonds b at once, lane by lane bit for bit equal to it, on the
/// sphere positions x and orientations q, psi_p the bonds' plastic rotations (which elastic
/// bonds keep). False, with g untouched, if a bond's relative rotation is beyond the small
/// angles (0.063 rad) that the lanes evaluate: bond_gradient then evaluates it.
bool bond_gradients(const BondLanes& b, const Vec3* x, const Quat* q, const Vec3* psi_p, Vec12* g);

}  // namespace tangle
