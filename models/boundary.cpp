#include "models/boundary.hpp"

#include <cmath>
#include <limits>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle {

Wall::Wall(std::string name, const Vec3& point, const Vec3& normal) : Boundary(std::move(name)), point_(point) {
  if (!(normal.allFinite() && normal.norm() > 0 && point.allFinite()))
    throw InputError("wall '" + this->name() + "': needs a finite point and a non-zero normal");
  normal_ = normal.normalized();
}

BoundaryContact Wall::contact(const Vec3& x, double r) const {
  BoundaryContact c;
  c.origin = point_;
  c.projector = normal_ * normal_.transpose();
  c.velocity = velocity;
  c.n = normal_;
  c.delta = overlap(x, r);
  return c;
}

Rod::Rod(std::string name, double x, double y, double radius, double bottom)
    : Boundary(std::move(name)), axis_(x, y, 0), radius_(radius), bottom_(bottom) {
  if (!(std::isfinite(radius) && radius > 0 && std::isfinite(x) && std::isfinite(y)))
    throw InputError("rod '" + this->name() + "': needs a finite position and a positive radius");
  if (!(bottom < std::numeric_limits<double>::infinity()))
    throw InputError("rod '" + this->name() + "': its bottom must be finite (or -infinity: no end below)");
}

void Boundary::set_extent(double extent) {
  if (extent != 0)
    throw InputError(std::string(kind()) + " '" + name() + "' has no size to set to " + number_text(extent) + " m");
}

void Rod::set_radius(double radius) {
  if (!(std::isfinite(radius) && radius > 0)) throw InputError("rod '" + name() + "': needs a positive radius");
  radius_ = radius;
}

double Rod::overlap(const Vec3& x, double r) const {
  const double distance = below_tip(x) ? (x - position()).norm() : horizontal_offset(x).norm();
  return r + radius_ - distance;
}

BoundaryContact Rod::contact(const Vec3& x, double r) const {
  BoundaryContact b;
  b.origin = position();
  b.projector = Mat3::Identity();
  b.velocity = velocity;
  if (below_tip(x)) {
    const Vec3 e = x - b.origin;
    const double distance = e.norm();  // > 0: x lies below the tip
    b.n = e / distance;
    b.delta = r + radius_ - distance;
    return b;
  }
  b.projector(2, 2) = 0;
  const Vec3 h = horizontal_offset(x);
  const double rho = h.norm();
  b.n = rho > 0 ? Vec3(h / rho) : Vec3::UnitX();
  b.delta = r + radius_ - rho;
  return b;
}

Mat3 Rod::normal_derivative(const Vec3& x) const {
  if (below_tip(x)) {
    const Vec3 e = x - position();
    const double distance = e.norm();
    const Vec3 n = e / distance;
    return (Mat3::Identity() - n * n.transpose()) / distance;
  }
  const Vec3 h = horizontal_offset(x);
  const double rho = h.norm();
  if (!(rho > 0)) return Mat3::Zero();
  const Vec3 u = h / rho;
  Mat3 ph = Mat3::Zero();
  ph(0, 0) = ph(1, 1) = 1;
  return (ph - u * u.transpose()) / rho;
}

double boundary_normal_energy(const NormalLaw& law, const Boundary& b, const Vec3& x, double r) {
  return law.energy(b.overlap(x, r), b.effective_diameter(r));
}

Vec6 boundary_normal_gradient(const NormalLaw& law, const Boundary& b, const Vec3& x, double r) {
  Vec6 g = Vec6::Zero();
  const BoundaryContact c = b.contact(x, r);
  const double fn = law.force(c.delta, b.effective_diameter(r));
  if (fn == 0) return g;
  g.head<3>() = -fn * c.n;
  return g;
}

Mat6 boundary_normal_hessian(const NormalLaw& law, const Boundary& b, const Vec3& x, double r) {
  Mat6 h = Mat6::Zero();
  const BoundaryContact c = b.contact(x, r);
  if (!(c.delta > 0)) return h;
  const double d_eff = b.effective_diameter(r);
  h.topLeftCorner<3, 3>() =
      law.stiffness(c.delta, d_eff) * c.n * c.n.transpose() - law.force(c.delta, d_eff) * b.normal_derivative(x);
  return h;
}

}  // namespace tangle
