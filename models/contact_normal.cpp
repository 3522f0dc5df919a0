#include "models/contact_normal.hpp"

#include <cmath>

namespace tangle {

double NormalLaw::energy(double delta, double d_eff) const {
  if (delta <= 0) return 0;
  if (kind == Kind::Hooke) return 0.5 * K_n * delta * delta;
  return 0.4 * K_n * delta * delta * std::sqrt(delta / d_eff);
}

double NormalLaw::force(double delta, double d_eff) const {
  if (delta <= 0) return 0;
  if (kind == Kind::Hooke) return K_n * delta;
  return K_n * delta * std::sqrt(delta / d_eff);
}

double NormalLaw::stiffness(double delta, double d_eff) const {
  if (delta <= 0) return 0;
  if (kind == Kind::Hooke) return K_n;
  return 1.5 * K_n * std::sqrt(delta / d_eff);
}

double sphere_overlap(const Vec3& xa, double ra, const Vec3& xb, double rb) {
  return ra + rb - (xb - xa).norm();
}

double contact_normal_energy(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb) {
  return law.energy(sphere_overlap(xa, ra, xb, rb), effective_diameter(ra, rb));
}

Vec12 contact_normal_gradient(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb) {
  Vec12 g = Vec12::Zero();
  const Vec3 d = xb - xa;
  const double r = d.norm();
  const double fn = law.force(ra + rb - r, effective_diameter(ra, rb));
  if (fn == 0) return g;
  const Vec3 gb = -fn * d / r;
  g.segment<3>(0) = -gb;
  g.segment<3>(6) = gb;
  return g;
}

Mat3 contact_normal_block(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb) {
  const Vec3 d = xb - xa;
  const double r = d.norm();
  const double delta = ra + rb - r, d_eff = effective_diameter(ra, rb);
  if (delta <= 0) return Mat3::Zero();
  const Vec3 n = d / r;
  const Mat3 nn = n * n.transpose();
  return law.stiffness(delta, d_eff) * nn - law.force(delta, d_eff) / r * (Mat3::Identity() - nn);
}

Mat12 contact_normal_hessian(const NormalLaw& law, const Vec3& xa, double ra, const Vec3& xb, double rb) {
  const Mat3 k = contact_normal_block(law, xa, ra, xb, rb);
  Mat12 h = Mat12::Zero();
  h.block<3, 3>(0, 0) = k;
  h.block<3, 3>(6, 6) = k;
  h.block<3, 3>(0, 6) = -k;
  h.block<3, 3>(6, 0) = -k;
  return h;
}

}  // namespace tangle
