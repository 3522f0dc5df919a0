// The explicit path's evaluation of kLanes bonds at once (models/bond.hpp BondLanes) against
// bond_gradient, the one-bond kernel that the derivative harness checks against finite
// differences: bit for bit in every lane, and the batches that lanes cannot take (yielding
// bonds, large relative rotations, the remainder) left to it.
#include <gtest/gtest.h>

#include <limits>

#include "fixtures.hpp"
#include "models/bond_term.hpp"

namespace tangle::test {
namespace {

constexpr double kD = 0.45e-3;     // sphere spacing and diameter [m]
constexpr int kSpheres = 2 * kLanes + 3;  // two full batches of kLanes bonds and a remainder of 2
constexpr int kBent = kLanes + 1;           // a sphere whose bonds are in the second batch

/// A straight chain of kSpheres spheres with unrelated reference orientations (Q0 != I), then
/// moved off its reference by small translations and rotations that differ sphere by sphere.
System deformed_chain(double yield = std::numeric_limits<double>::infinity(), double extra_rotation = 0) {
  System sys;
  std::vector<Quat> q;
  for (int k = 0; k < kSpheres; ++k) q.push_back(exp_map(Vec3(0.3 * k, -0.7 + 0.2 * k, 0.1 * k * k)));
  BeamStiffness st = rectangular_section(0.48e-3, 0.43e-3);
  st.yield_moment = yield;
  add_chain(sys, "chain", straight(Vec3::Zero(), Vec3::UnitX(), kSpheres, kD), kD / 2, st, Vec3::UnitZ(), q);
  Spheres& s = sys.spheres;
  for (int k = 0; k < kSpheres; ++k) {
    s.x[k] += 1e-3 * kD * Vec3(std::sin(k), std::cos(2.0 * k), std::sin(3.0 * k + 1));
    s.q[k] = exp_map(Vec3(0.01 * std::cos(k), -0.004 * k, 0.007 * std::sin(2.0 * k))) * s.q[k];
  }
  s.q[kBent] = exp_map(Vec3(0, extra_rotation, 0)) * s.q[kBent];
  return sys;
}

/// Forces and torques of the bond term on a system, through add_stencil_forces.
std::pair<std::vector<Vec3>, std::vector<Vec3>> term_forces(const System& sys) {
  BondTerm term(sys);
  std::vector<Vec3> f(sys.spheres.size(), Vec3::Zero()), t(sys.spheres.size(), Vec3::Zero());
  ForceStats stats;
  ForceBuffers buffers{f.data(), t.data(), stats, 0};
  term.add_stencil_forces(sys.spheres, 1e-8, buffers);
  return {f, t};
}

/// The same, one bond_gradient after the other in bond order.
std::pair<std::vector<Vec3>, std::vector<Vec3>> one_by_one(const System& sys) {
  const Spheres& s = sys.spheres;
  std::vector<Vec3> f(s.size(), Vec3::Zero()), t(s.size(), Vec3::Zero());
  for (const Bond& b : sys.bonds) {
    const Vec12 g = bond_gradient(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j]);
    f[b.i] -= g.segment<3>(0);
    t[b.i] -= g.segment<3>(3);
    f[b.j] -= g.segment<3>(6);
    t[b.j] -= g.segment<3>(9);
  }
  return {f, t};
}

TEST(BondLanes, EachLaneIsBondGradientBitForBit) {
  const System sys = deformed_chain();
  const Spheres& s = sys.spheres;
  const std::vector<Vec3> plastic(sys.bonds.size(), Vec3::Zero());
  for (int first : {0, kLanes}) {
    const std::optional<BondLanes> lanes = bond_lanes(&sys.bonds[first]);
    ASSERT_TRUE(lanes);
    Vec12 g[kLanes];
    ASSERT_TRUE(bond_gradients(*lanes, s.x.data(), s.q.data(), &plastic[first], g));
    for (int l = 0; l < kLanes; ++l) {
      const Bond& b = sys.bonds[first + l];
      const Vec12 expected = bond_gradient(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j]);
      ASSERT_GT(expected.norm(), 0);
      for (int c = 0; c < 12; ++c) EXPECT_EQ(g[l][c], expected[c]) << "bond " << first + l << ", component " << c;
    }
  }
}

TEST(BondLanes, RotationBeyondTheSeriesIsRefused) {
  const System sys = deformed_chain(std::numeric_limits<double>::infinity(), 0.2);  // the second batch's first two bonds bend by 0.2 rad
  const std::vector<Vec3> plastic(sys.bonds.size(), Vec3::Zero());
  Vec12 g[kLanes];
  EXPECT_FALSE(bond_gradients(*bond_lanes(&sys.bonds[kLanes]), sys.spheres.x.data(), sys.spheres.q.data(),
                              &plastic[kLanes], g));
  EXPECT_TRUE(bond_gradients(*bond_lanes(&sys.bonds[0]), sys.spheres.x.data(), sys.spheres.q.data(), &plastic[0], g));
}

TEST(BondLanes, BondsThatCanYieldHaveNoLanes) {
  EXPECT_FALSE(bond_lanes(&deformed_chain(1e-3).bonds[0]));
}

TEST(BondLanes, TermForcesEqualOneBondAtATime) {
  // Lanes for the first batch, the one-bond kernel for the bent second batch and the remainder;
  // then a chain whose bonds can all yield (below their yield moment), all one by one.
  for (const System& sys : {deformed_chain(std::numeric_limits<double>::infinity(), 0.2), deformed_chain(1.0)}) {
    const auto [f, t] = term_forces(sys);
    const auto [f_ref, t_ref] = one_by_one(sys);
    for (int k = 0; k < kSpheres; ++k) {
      EXPECT_EQ(f[k], f_ref[k]) << "force on sphere " << k;
      EXPECT_EQ(t[k], t_ref[k]) << "torque on sphere " << k;
    }
  }
}

}  // namespace
}  // namespace tangle::test
