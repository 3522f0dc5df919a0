#include "src/build/bond_reference.hpp"

#include <cmath>

#include "src/core/errors.hpp"

namespace tangle {

BeamStiffness beam_stiffness(const SectionSpec& section, const MaterialSpec& material, double yield_stress) {
  const double E = material.young_modulus, G = material.shear_modulus(), A = section.area();
  BeamStiffness s;
  s.EA = E * A;
  s.GA = G * A;
  s.EI1 = E * section.inertia_e1();
  s.EI2 = E * section.inertia_e2();
  s.GJ = G * section.torsion_constant();
  if (yield_stress > 0) s.yield_moment = yield_stress * section.plastic_modulus();
  return s;
}

Bond make_bond(int i, int j, const Vec3& Xi, const Quat& qi0, const Vec3& Xj, const Quat& qj0,
               const Vec3& e1_world, const BeamStiffness& s) {
  Bond b;
  b.i = i;
  b.j = j;
  const Vec3 d = Xj - Xi;
  b.r0 = d.norm();
  TANGLE_CHECK(b.r0 > 0 && std::isfinite(b.r0), "bond between coincident sphere centres");
  const Mat3 Ri = qi0.toRotationMatrix(), Rj = qj0.toRotationMatrix();
  b.b_i = Ri.transpose() * d;
  b.b_j = Rj.transpose() * (-d);
  b.Q0 = (qi0.conjugate() * qj0).normalized();
  b.t = b.b_i / b.r0;
  Vec3 e1 = Ri.transpose() * e1_world;
  e1 -= b.t * b.t.dot(e1);
  TANGLE_CHECK(e1.norm() > 1e-9, "section axis e1 is parallel to the bond axis");
  b.e1 = e1.normalized();
  b.e2 = b.t.cross(b.e1);
  b.k_r = s.EA / b.r0;
  b.k_s = s.GA / b.r0;
  b.k_b1 = s.EI1 / b.r0;
  b.k_b2 = s.EI2 / b.r0;
  b.k_t = s.GJ / b.r0;
  b.yield_moment = s.yield_moment;
  return b;
}

}  // namespace tangle
