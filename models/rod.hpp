#pragma once
// Sphere-vertical-cylinder contact (DESIGN 3.3, the "claws"): axis parallel to z through
// (x, y), radius R_c. With h = horizontal offset of the sphere centre from the axis and
// rho = |h|: delta = r + R_c - rho, d_eff = 2 d D / (d + D) with D = 2 R_c, i.e. the rod acts
// as a sphere of its own diameter in the plane normal to its axis (exact curvature across
// the axis, the stiffer of the two principal directions). Same NormalLaw as sphere-sphere.
// Stencil: one sphere, dofs [x, theta]. A moving rod is a prescribed axis position (the
// caller advances x, y) and `velocity`, used by contact damping and the explicit friction law.
// Friction (friction.hpp, "a sphere on a prescribed boundary"): the rod is body a with
// reference point x_a = (x, y, 0), projector A = P_h = diag(1, 1, 0), normal n = h/rho,
// contact point p = x - (r - delta/2) n; k_t and mu as between spheres. The tangent plane
// holds the axis direction z and the horizontal tangent h^ x z.
#include <string>

#include "models/contact_normal.hpp"
#include "models/friction.hpp"

namespace tangle {

struct Rod {
  std::string name;
  double x = 0, y = 0;           ///< current axis position [m]
  double radius = 0.5e-3;        ///< R_c [m]
  Vec3 velocity = Vec3::Zero();  ///< prescribed velocity (horizontal) [m/s] (damping, explicit friction)
  bool active = true;
};

/// Overlap delta = r + R_c - rho [m].
double rod_overlap(const Rod& c, const Vec3& x, double r);
/// Energy E(delta) [J] with d_eff = effective_diameter(r, R_c).
double rod_energy(const NormalLaw& law, const Rod& c, const Vec3& x, double r);
/// Gradient [dE/dx, dE/dtheta] = [-F_n h/rho, 0] [N, N m].
Vec6 rod_gradient(const NormalLaw& law, const Rod& c, const Vec3& x, double r);
/// Hessian: translation block F_n' u u^T - (F_n/rho)(P_h - u u^T), u = h/rho,
/// P_h = diag(1, 1, 0) [N/m]; rest zero.
Mat6 rod_hessian(const NormalLaw& law, const Rod& c, const Vec3& x, double r);
/// The rod seen from a sphere at x: origin = (x_c, y_c, 0), A = P_h, n = h/rho (e_x when the
/// centre is on the axis, where the normal is undefined), delta, velocity.
BoundaryContact rod_contact(const Rod& c, const Vec3& x, double r);

}  // namespace tangle
