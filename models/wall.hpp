#pragma once
// Sphere-plane contact (DESIGN 3.3): plane through `point` with unit normal m into the free
// side; delta = r - (x - point).m, d_eff = 2 d = 4 r (a plane is a sphere of infinite
// diameter), same NormalLaw as sphere-sphere. Stencil: one sphere, dofs [x, theta].
// A moving wall is a prescribed `point` (the caller advances it) and `velocity` [m/s], the
// rate at which it moves, used by contact damping and by the explicit friction law.
// Friction (friction.hpp, "a sphere on a prescribed boundary"): the wall is body a with
// reference point x_a = point, projector A = m m^T, normal n = m, contact point
// p = x - (r - delta/2) m; k_t and mu as between spheres.
#include <string>

#include "models/contact_normal.hpp"
#include "models/friction.hpp"

namespace tangle {

struct Wall {
  std::string name;
  Vec3 point = Vec3::Zero();     ///< a point of the plane, current position [m]
  Vec3 normal = Vec3::UnitZ();   ///< unit normal into the free side
  Vec3 velocity = Vec3::Zero();  ///< prescribed velocity of the plane [m/s] (damping, explicit friction)
  bool active = true;
};

/// Overlap delta = r - (x - point).m [m].
double wall_overlap(const Wall& w, const Vec3& x, double r);
/// Energy E(delta) [J] with d_eff = 4 r.
double wall_energy(const NormalLaw& law, const Wall& w, const Vec3& x, double r);
/// Gradient [dE/dx, dE/dtheta] = [-F_n m, 0] [N, N m].
Vec6 wall_gradient(const NormalLaw& law, const Wall& w, const Vec3& x, double r);
/// Hessian: translation block F_n' m m^T [N/m], rest zero.
Mat6 wall_hessian(const NormalLaw& law, const Wall& w, const Vec3& x, double r);
/// The wall seen from a sphere at x: origin = point, A = m m^T, n = m, delta, velocity.
BoundaryContact wall_contact(const Wall& w, const Vec3& x, double r);

}  // namespace tangle
