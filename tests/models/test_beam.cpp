// Model-level analytic checks of a bonded rod (no solver: the global Hessian at the reference
// state, reduced to the free dofs, solved with SimplicialLDLT).
//
// Discrete model vs Timoshenko: with k_s = GA/s the shear term stores 1/2 GA gamma^2 per unit
// length, gamma = chord angle minus mean section rotation, i.e. shear factor k = 1. For a
// cantilever under tip force P the bond moments equal the beam moment at the bond midpoints,
// so node rotations are exact and the deflection is the trapezoidal rule of them:
//   w_tip = P L^3/(3EI) + P L/(GA) - P L s^2/(12 EI)   (exact for this model),
// i.e. a relative deficit s^2/(4L^2) of the bending part (the trapezoidal rule of a
// concave rotation field).
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>

#include "fixtures.hpp"
#include "models/dofs.hpp"
#include "models/model.hpp"

namespace tangle::test {
namespace {

constexpr double kD = 0.45e-3;

struct Cantilever {
  System sys;
  int tip;
};

Cantilever make_cantilever(double spacing, double length, const BeamStiffness& st) {
  Cantilever c;
  const int n = static_cast<int>(std::lround(length / spacing)) + 1;
  const Quat q0 = exp_map(Vec3(0.3, 0.2, -0.1));  // arbitrary body frames
  add_chain(c.sys, "rod", straight(Vec3::Zero(), Vec3::UnitX(), n, spacing), 0.5 * kD, st, Vec3::UnitZ(),
            std::vector<Quat>(n, q0));
  c.sys.self_contact = false;
  c.tip = n - 1;
  return c;
}

/// Displacement/rotation of the tip under a generalised load on the tip's 6 dofs.
Vec6 tip_response(const Cantilever& c, const Vec6& load) {
  SceneSpec sc = bare_scene(0);
  sc.contact.self_contact = false;
  Model m(c.sys, sc);
  ContactHistory h;
  const Eigen::SparseMatrix<double> H = m.hessian(c.sys.spheres, {}, h);
  DofMask mask(c.sys.spheres.size());
  mask.fix_sphere(0);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(H.rows());
  f.segment<6>(6 * c.tip) = load;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(mask.restrict(H));
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd u = mask.expand(ldlt.solve(mask.restrict(f)));
  return u.segment<6>(6 * c.tip);
}

void check_bending(double spacing, double tol) {
  const double L = 20 * kD, P = 1e-3;
  const BeamStiffness st = circular_section(kD);
  const Cantilever c = make_cantilever(spacing, L, st);
  Vec6 load = Vec6::Zero();
  load[2] = P;
  const double w = tip_response(c, load)[2];
  const double timoshenko = P * L * L * L / (3 * st.EI1) + P * L / st.GA;
  const double discrete = timoshenko - P * L * spacing * spacing / (12 * st.EI1);
  EXPECT_NEAR(w / timoshenko, 1.0, tol) << "s/d = " << spacing / kD;
  EXPECT_NEAR(w / discrete, 1.0, 1e-7) << "s/d = " << spacing / kD;
}

TEST(Cantilever, TipDeflectionTimoshenkoAtSpacingD) { check_bending(kD, 0.02); }
TEST(Cantilever, TipDeflectionTimoshenkoAtSpacingQuarterD) { check_bending(kD / 4, 0.005); }

TEST(Cantilever, RectangularSectionBothAxes) {
  const double L = 20 * kD, P = 1e-3, s = kD / 2;
  const BeamStiffness st = rectangular_section(0.48e-3, 0.43e-3);
  const Cantilever c = make_cantilever(s, L, st);
  // e1 = z (world): bending about e1 deflects along y; about e2 = t x e1 = -y deflects along z.
  Vec6 ly = Vec6::Zero(), lz = Vec6::Zero();
  ly[1] = P;
  lz[2] = P;
  const double wy = tip_response(c, ly)[1], wz = tip_response(c, lz)[2];
  EXPECT_NEAR(wy / (P * L * L * L / (3 * st.EI1) + P * L / st.GA - P * L * s * s / (12 * st.EI1)), 1.0, 1e-7);
  EXPECT_NEAR(wz / (P * L * L * L / (3 * st.EI2) + P * L / st.GA - P * L * s * s / (12 * st.EI2)), 1.0, 1e-7);
}

TEST(Cantilever, AxialAndTorsionalCompliance) {
  const double L = 20 * kD, s = kD / 2;
  const BeamStiffness st = circular_section(kD);
  const Cantilever c = make_cantilever(s, L, st);
  Vec6 axial = Vec6::Zero(), torque = Vec6::Zero();
  axial[0] = 1.0;
  torque[3] = 1e-4;
  EXPECT_NEAR(tip_response(c, axial)[0] / (L / st.EA), 1.0, 1e-9);
  EXPECT_NEAR(tip_response(c, torque)[3] / (1e-4 * L / st.GJ), 1.0, 1e-9);
}

}  // namespace
}  // namespace tangle::test
