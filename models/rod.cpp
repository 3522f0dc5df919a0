#include "models/rod.hpp"

#include "src/core/errors.hpp"

namespace tangle {
namespace {
Vec3 horizontal_offset(const Rod& c, const Vec3& x) { return Vec3(x.x() - c.x, x.y() - c.y, 0); }
}  // namespace

double rod_overlap(const Rod& c, const Vec3& x, double r) {
  return r + c.radius - horizontal_offset(c, x).norm();
}

double rod_energy(const NormalLaw& law, const Rod& c, const Vec3& x, double r) {
  return law.energy(rod_overlap(c, x, r), effective_diameter(r, c.radius));
}

Vec6 rod_gradient(const NormalLaw& law, const Rod& c, const Vec3& x, double r) {
  Vec6 g = Vec6::Zero();
  const Vec3 h = horizontal_offset(c, x);
  const double rho = h.norm();
  const double fn = law.force(r + c.radius - rho, effective_diameter(r, c.radius));
  if (fn == 0) return g;
  TANGLE_DEBUG_ASSERT(rho > 0);
  g.head<3>() = -fn * h / rho;
  return g;
}

BoundaryContact rod_contact(const Rod& c, const Vec3& x, double r) {
  BoundaryContact b;
  b.origin = Vec3(c.x, c.y, 0);
  b.projector = Mat3::Identity();
  b.projector(2, 2) = 0;
  b.velocity = c.velocity;
  const Vec3 h = horizontal_offset(c, x);
  const double rho = h.norm();
  b.n = rho > 0 ? Vec3(h / rho) : Vec3::UnitX();
  b.delta = r + c.radius - rho;
  return b;
}

Mat6 rod_hessian(const NormalLaw& law, const Rod& c, const Vec3& x, double r) {
  Mat6 m = Mat6::Zero();
  const Vec3 h = horizontal_offset(c, x);
  const double rho = h.norm();
  const double delta = r + c.radius - rho, d_eff = effective_diameter(r, c.radius);
  if (delta <= 0) return m;
  const Vec3 u = h / rho;
  const Mat3 uu = u * u.transpose();
  Mat3 ph = Mat3::Zero();
  ph(0, 0) = ph(1, 1) = 1;
  m.topLeftCorner<3, 3>() = law.stiffness(delta, d_eff) * uu - law.force(delta, d_eff) / rho * (ph - uu);
  return m;
}

}  // namespace tangle
