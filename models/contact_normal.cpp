#include "models/contact_normal.hpp"

#include <cmath>

#include "src/core/errors.hpp"

namespace tangle {

NormalLawKind hertz_law();  // normal_laws/hertz.cpp
NormalLawKind hooke_law();  // normal_laws/hooke.cpp

const std::vector<NormalLawKind>& normal_laws() {
  static const std::vector<NormalLawKind> table = {
      hertz_law(),
      hooke_law(),
  };
  return table;
}

std::vector<std::string> normal_law_names() {
  std::vector<std::string> names;
  for (const NormalLawKind& k : normal_laws()) names.push_back(k.name);
  return names;
}

NormalLaw normal_law(const std::string& name, double K_n) {
  for (const NormalLawKind& k : normal_laws())
    if (k.name == name) return {&k, K_n};
  TANGLE_CHECK(false, "no normal contact law named '" + name + "'");
  return {};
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
