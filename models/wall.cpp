#include "models/wall.hpp"

namespace tangle {

double wall_overlap(const Wall& w, const Vec3& x, double r) { return r - (x - w.point).dot(w.normal); }

double wall_energy(const NormalLaw& law, const Wall& w, const Vec3& x, double r) {
  return law.energy(wall_overlap(w, x, r), 4 * r);
}

Vec6 wall_gradient(const NormalLaw& law, const Wall& w, const Vec3& x, double r) {
  Vec6 g = Vec6::Zero();
  g.head<3>() = -law.force(wall_overlap(w, x, r), 4 * r) * w.normal;
  return g;
}

Mat6 wall_hessian(const NormalLaw& law, const Wall& w, const Vec3& x, double r) {
  Mat6 h = Mat6::Zero();
  h.topLeftCorner<3, 3>() = law.stiffness(wall_overlap(w, x, r), 4 * r) * w.normal * w.normal.transpose();
  return h;
}

BoundaryContact wall_contact(const Wall& w, const Vec3& x, double r) {
  BoundaryContact c;
  c.origin = w.point;
  c.projector = w.normal * w.normal.transpose();
  c.velocity = w.velocity;
  c.n = w.normal;
  c.delta = wall_overlap(w, x, r);
  return c;
}

}  // namespace tangle
