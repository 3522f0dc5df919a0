// Model-level analytic checks of a bonded rod (no solver: the global Hessian at the reference
// state, reduced to the free dofs, solved with SimplicialLDLT; validation/analytic_benchmarks.hpp
// derives the discrete model's Timoshenko tip deflection, exact for this model).
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "models/rotation.hpp"
#include "tests/validation/expect_benchmark.hpp"
#include "validation/analytic_benchmarks.hpp"

namespace tangle::test {
namespace {

using validation::bonded_rod_tip_deflection;
using validation::clamped_tip_response;

constexpr double kD = 0.45e-3;

/// Straight rod along x at spacing s, arbitrary body frames, section axis e1 = z.
System cantilever(double spacing, double length, const BeamStiffness& st) {
  System sys;
  const int n = static_cast<int>(std::lround(length / spacing)) + 1;
  const Quat q0 = exp_map(Vec3(0.3, 0.2, -0.1));
  add_chain(sys, "rod", straight(Vec3::Zero(), Vec3::UnitX(), n, spacing), 0.5 * kD, st, Vec3::UnitZ(),
            std::vector<Quat>(n, q0));
  return sys;
}

// Circular section, tip force normal to the rod: against continuum Timoshenko (the
// discretisation deficit) and against the bonded-rod formula (exact).
TEST(Cantilever, TipDeflectionTimoshenkoAtSpacingD) {
  expect_within_tolerance(validation::cantilever_vs_timoshenko(1.0));
  expect_within_tolerance(validation::cantilever_vs_bonded_rod(1.0));
}
TEST(Cantilever, TipDeflectionTimoshenkoAtSpacingQuarterD) {
  expect_within_tolerance(validation::cantilever_vs_timoshenko(0.25));
  expect_within_tolerance(validation::cantilever_vs_bonded_rod(0.25));
}

TEST(Cantilever, RectangularSectionBothAxes) {
  const double L = 20 * kD, P = 1e-3, s = kD / 2;
  const BeamStiffness st = rectangular_section(0.48e-3, 0.43e-3);
  const System c = cantilever(s, L, st);
  // e1 = z (world): bending about e1 deflects along y; about e2 = t x e1 = -y deflects along z.
  Vec6 ly = Vec6::Zero(), lz = Vec6::Zero();
  ly[1] = P;
  lz[2] = P;
  const double wy = clamped_tip_response(c, ly)[1], wz = clamped_tip_response(c, lz)[2];
  EXPECT_NEAR(wy / bonded_rod_tip_deflection(P, L, s, st.EI1, st.GA), 1.0, 1e-7);
  EXPECT_NEAR(wz / bonded_rod_tip_deflection(P, L, s, st.EI2, st.GA), 1.0, 1e-7);
}

TEST(Cantilever, AxialAndTorsionalCompliance) {
  const double L = 20 * kD, s = kD / 2;
  const BeamStiffness st = circular_section(kD);
  const System c = cantilever(s, L, st);
  Vec6 axial = Vec6::Zero(), torque = Vec6::Zero();
  axial[0] = 1.0;
  torque[3] = 1e-4;
  EXPECT_NEAR(clamped_tip_response(c, axial)[0] / (L / st.EA), 1.0, 1e-9);
  EXPECT_NEAR(clamped_tip_response(c, torque)[3] / (1e-4 * L / st.GJ), 1.0, 1e-9);
}

}  // namespace
}  // namespace tangle::test
