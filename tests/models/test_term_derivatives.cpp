// Every term through the derivative harness, regime by regime.
#include <gtest/gtest.h>

#include "derivative_harness.hpp"
#include "fixtures.hpp"
#include "models/bond.hpp"
#include "models/contact_normal.hpp"
#include "models/friction.hpp"
#include "models/boundary.hpp"

namespace tangle::test {
namespace {

constexpr double kD = 0.45e-3;  // sphere diameter [m]

Mat3 rotation(const Vec3& axis_angle) { return exp_map(axis_angle).toRotationMatrix(); }

// ---- bond --------------------------------------------------------------------------------

struct BondCase {
  Bond bond;
  Vec3 psi_p_old = Vec3::Zero();
};

/// A staple-wire bond of length d between two spheres with unrelated reference orientations
/// (so Q0 != I and b_i != -b_j in body coordinates).
BondCase staple_bond(double yield = std::numeric_limits<double>::infinity()) {
  BeamStiffness st = rectangular_section(0.48e-3, 0.43e-3);
  st.yield_moment = yield;
  const Quat qi = exp_map(Vec3(0.3, -0.7, 0.2)), qj = exp_map(Vec3(-1.1, 0.4, 0.9));
  return {make_bond(0, 1, Vec3(0, 0, 0), qi, Vec3(kD, 0, 0), qj, Vec3::UnitZ(), st)};
}

StencilState bond_reference() {
  return {{Vec3(0, 0, 0), Vec3(kD, 0, 0)},
          {exp_map(Vec3(0.3, -0.7, 0.2)), exp_map(Vec3(-1.1, 0.4, 0.9))}};
}

Stencil bond_stencil(const std::string& name, const BondCase& c, const StencilState& s) {
  Stencil st;
  st.name = name;
  st.state = s;
  st.length = kD;
  st.energy = [c](const StencilState& z) { return bond_energy(c.bond, z.x[0], z.q[0], z.x[1], z.q[1], c.psi_p_old); };
  st.gradient = [c](const StencilState& z) -> Eigen::VectorXd {
    return bond_gradient(c.bond, z.x[0], z.q[0], z.x[1], z.q[1], c.psi_p_old);
  };
  st.hessian = [c](const StencilState& z) -> Eigen::MatrixXd {
    return bond_hessian(c.bond, z.x[0], z.q[0], z.x[1], z.q[1], c.psi_p_old);
  };
  return st;
}

/// Rotate sphere j about a world axis by angle (left).
StencilState rotate_j(StencilState s, const Vec3& axis_angle) {
  s.q[1] = (exp_map(axis_angle) * s.q[1]).normalized();
  return s;
}

TEST(BondDerivatives, Reference) {
  HarnessOptions o;
  o.must_load = false;
  o.grad_atol = 1e-12;
  const Stencil st = bond_stencil("reference", staple_bond(), bond_reference());
  EXPECT_LT(st.gradient(st.state).norm(), 1e-9);
  check_derivatives(st, o);
}

TEST(BondDerivatives, Stretch) {
  StencilState s = bond_reference();
  s.x[1].x() += 0.01 * kD;
  check_derivatives(bond_stencil("stretch", staple_bond(), s));
}

TEST(BondDerivatives, Shear) {
  StencilState s = bond_reference();
  s.x[1] += Vec3(0, 0.03, 0.02) * kD;
  check_derivatives(bond_stencil("shear", staple_bond(), s));
}

TEST(BondDerivatives, BendAboutE1) {
  check_derivatives(bond_stencil("bend e1", staple_bond(), rotate_j(bond_reference(), 0.2 * Vec3::UnitZ())));
}

TEST(BondDerivatives, BendAboutE2) {
  check_derivatives(bond_stencil("bend e2", staple_bond(), rotate_j(bond_reference(), 0.2 * Vec3::UnitY())));
}

TEST(BondDerivatives, Twist) {
  check_derivatives(bond_stencil("twist", staple_bond(), rotate_j(bond_reference(), 0.3 * Vec3::UnitX())));
}

TEST(BondDerivatives, TinyRotationUsesSmallAngleBranch) {
  check_derivatives(bond_stencil("tiny bend", staple_bond(), rotate_j(bond_reference(), Vec3(1e-6, 2e-6, -1e-6))));
}

StencilState combined_large(const StencilState& ref, const Mat3& Q) {
  StencilState s = rotate_j(ref, Vec3(0.25, 0.4, -0.3));  // bend + twist
  s.x[1] += Vec3(0.02, -0.03, 0.04) * kD;                 // stretch + shear
  s.q[0] = (exp_map(Vec3(0.05, -0.02, 0.03)) * s.q[0]).normalized();
  return moved_state(s, Q, Vec3(1e-3, -2e-3, 5e-4));
}

TEST(BondDerivatives, CombinedLargeRotation) {
  const Mat3 Q = rotation(Vec3(1, 2, -1).normalized() * 2.2);  // 126 degrees of the whole pair
  check_derivatives(bond_stencil("combined large", staple_bond(), combined_large(bond_reference(), Q)));
}

TEST(BondDerivatives, Objectivity) {
  const StencilState s = combined_large(bond_reference(), Mat3::Identity());
  const Mat3 Q = rotation(Vec3(-0.3, 1, 0.5).normalized() * 2.7);
  const Stencil a = bond_stencil("objectivity", staple_bond(), s);
  const Stencil b = bond_stencil("objectivity", staple_bond(), moved_state(s, Q, Vec3(0.01, 0.02, -0.03)));
  check_objectivity(a, b, Q);
}

TEST(BondDerivatives, PlasticHingeYielding) {
  // Yield moment well below the elastic moment of a 0.2 rad bend, anisotropic k_b.
  BondCase c = staple_bond(0.05);
  c.psi_p_old = 0.01 * c.bond.e1 - 0.02 * c.bond.e2;
  const StencilState s = rotate_j(bond_reference(), Vec3(0.02, 0.15, 0.2));
  const Vec3 pp = bond_plastic_rotation(c.bond, s.q[0], s.q[1], c.psi_p_old);
  ASSERT_GT((pp - c.psi_p_old).norm(), 1e-3) << "the hinge must yield in this regime";
  HarnessOptions o;
  o.hess_energy_rtol = 1e-3;
  check_derivatives(bond_stencil("plastic", c, s), o);
  // moment on the yield surface
  const Vec3 psi = bond_rotation(c.bond, s.q[0], s.q[1]);
  const double m1 = c.bond.k_b1 * (psi - pp).dot(c.bond.e1), m2 = c.bond.k_b2 * (psi - pp).dot(c.bond.e2);
  EXPECT_NEAR(std::hypot(m1, m2), 0.05, 1e-12);
  EXPECT_NEAR(pp.dot(c.bond.t), 0, 1e-15);
}

// ---- normal contact ------------------------------------------------------------------------

Stencil contact_stencil(const std::string& name, const NormalLaw& law, double gap, double L) {
  const double r = 0.5 * kD;
  Stencil st;
  st.name = name;
  const Vec3 dir = Vec3(0.3, -0.5, 0.8).normalized();
  st.state = {{Vec3(1e-3, 2e-3, 0), Vec3(1e-3, 2e-3, 0) + (kD + gap) * dir}, {Quat::Identity(), exp_map(Vec3(0.1, 0.2, 0.3))}};
  st.length = L;
  st.energy = [=](const StencilState& z) { return contact_normal_energy(law, z.x[0], r, z.x[1], r); };
  st.gradient = [=](const StencilState& z) -> Eigen::VectorXd { return contact_normal_gradient(law, z.x[0], r, z.x[1], r); };
  st.hessian = [=](const StencilState& z) -> Eigen::MatrixXd { return contact_normal_hessian(law, z.x[0], r, z.x[1], r); };
  return st;
}

TEST(ContactNormalDerivatives, Separated) {
  for (const NormalLawKind& kind : normal_laws()) {  // every law of the table
    SCOPED_TRACE(kind.name);
    const Stencil st = contact_stencil("separated", {&kind, 1e5}, 0.01 * kD, kD);
    HarnessOptions o;
    o.must_load = false;
    check_derivatives(st, o);
    EXPECT_EQ(st.energy(st.state), 0.0);
    EXPECT_EQ(st.gradient(st.state).norm(), 0.0);
    EXPECT_EQ(st.hessian(st.state).norm(), 0.0);
  }
}

/// Touching (delta = 1e-6 d): steps are taken relative to delta, so looser tolerances.
HarnessOptions touching_options() {
  HarnessOptions o;
  o.step = 1e-3;
  o.energy_step = 1e-2;
  o.grad_rtol = 1e-5;
  o.hess_rtol = 1e-4;
  o.hess_energy_rtol = 1e-3;
  return o;
}

TEST(ContactNormalDerivatives, Touching) {
  const double delta = 1e-6 * kD;
  for (const NormalLawKind& kind : normal_laws())
    check_derivatives(contact_stencil("touching " + kind.name, {&kind, 1e5}, -delta, delta), touching_options());
}

TEST(ContactNormalDerivatives, Deep) {
  for (const NormalLawKind& kind : normal_laws())
    check_derivatives(contact_stencil("deep " + kind.name, {&kind, 1e5}, -0.2 * kD, kD));
}

TEST(ContactNormalDerivatives, Objectivity) {
  const Stencil a = contact_stencil("objectivity", normal_law("hertz", 1e5), -0.05 * kD, kD);
  const Mat3 Q = rotation(Vec3(0.4, -2.0, 0.7));
  Stencil b = a;
  b.state = moved_state(a.state, Q, Vec3(0.3, 0.2, 0.1));
  check_objectivity(a, b, Q);
}

// ---- walls and rods ------------------------------------------------------------------------

/// One sphere touching a boundary with overlap delta: its normal contact (boundary.hpp).
template <class B>
Stencil boundary_stencil(const std::string& name, const B& boundary, const Vec3& x, double L) {
  const double r = 0.5 * kD;
  Stencil st;
  st.name = name;
  st.state = {{x}, {exp_map(Vec3(0.5, 0, 0))}};
  st.length = L;
  const NormalLaw law = normal_law("hertz", 1e5);
  st.energy = [=](const StencilState& z) { return boundary_normal_energy(law, boundary, z.x[0], r); };
  st.gradient = [=](const StencilState& z) -> Eigen::VectorXd {
    return boundary_normal_gradient(law, boundary, z.x[0], r);
  };
  st.hessian = [=](const StencilState& z) -> Eigen::MatrixXd {
    return boundary_normal_hessian(law, boundary, z.x[0], r);
  };
  return st;
}

Stencil wall_stencil(const std::string& name, const Wall& w, double delta, double L) {
  const double r = 0.5 * kD;
  return boundary_stencil(name, w, w.point() + (r - delta) * w.normal() + Vec3(1e-3, -2e-3, 3e-3).cross(w.normal()), L);
}

const Wall kTiltedWall("wall", Vec3(0.01, 0.02, -0.005), Vec3(0.2, -0.3, 0.9));

TEST(WallDerivatives, Regimes) {
  const Wall& w = kTiltedWall;
  HarnessOptions apart;
  apart.must_load = false;
  check_derivatives(wall_stencil("wall separated", w, -0.01 * kD, kD), apart);
  check_derivatives(wall_stencil("wall touching", w, 1e-6 * kD, 1e-6 * kD), touching_options());
  check_derivatives(wall_stencil("wall deep", w, 0.2 * kD, kD));
  // Hertz on a plane: d_eff = 2 d
  const Stencil st = wall_stencil("wall force", w, 0.01 * kD, kD);
  const double delta = 0.01 * kD;
  EXPECT_NEAR(st.gradient(st.state).head<3>().norm(), 1e5 * std::pow(delta, 1.5) / std::sqrt(2 * kD), 1e-12);
}

TEST(WallDerivatives, Objectivity) {
  const Wall& w = kTiltedWall;
  const Mat3 Q = rotation(Vec3(1.0, 0.5, -2.0));
  const Vec3 c(0.1, 0.2, 0.3);
  const Wall wm("moved", Q * w.point() + c, Q * w.normal());
  const Stencil a = wall_stencil("wall", w, 0.05 * kD, kD);
  Stencil b = wall_stencil("wall", wm, 0.05 * kD, kD);
  b.state = moved_state(a.state, Q, c);
  check_objectivity(a, b, Q);
}

Stencil rod_stencil(const std::string& name, const Rod& c, double delta, double L) {
  const double r = 0.5 * kD;
  const Vec3 u = Vec3(0.6, -0.8, 0);
  return boundary_stencil(name, c, c.axis() + Vec3(0, 0, 0.004) + (r + c.radius() - delta) * u, L);
}

const Rod kRod("rod", 0.02, -0.01, 0.5e-3);

TEST(RodDerivatives, Regimes) {
  HarnessOptions apart;
  apart.must_load = false;
  check_derivatives(rod_stencil("rod separated", kRod, -0.01 * kD, kD), apart);
  check_derivatives(rod_stencil("rod touching", kRod, 1e-6 * kD, 1e-6 * kD), touching_options());
  check_derivatives(rod_stencil("rod deep", kRod, 0.2 * kD, kD));
}

TEST(RodDerivatives, ObjectivityAboutTheAxisDirection) {
  const Mat3 Q = rotation(Vec3(0, 0, 1.3));  // rods are vertical: rotations about z
  const Vec3 t(0.01, -0.02, 0.5);
  const Vec3 axis = Q * kRod.axis() + t;
  const Rod cm("moved", axis.x(), axis.y(), kRod.radius());
  const Stencil a = rod_stencil("rod", kRod, 0.05 * kD, kD);
  Stencil b = rod_stencil("rod", cm, 0.05 * kD, kD);
  b.state = moved_state(a.state, Q, t);
  check_objectivity(a, b, Q);
}

/// kRod with an end: the centre of its lower hemisphere, the tip, at z = 3 mm.
const Rod kRodWithEnd("rod with an end", 0.02, -0.01, 0.5e-3, 3e-3);
/// From the tip to a sphere under it, 32 degrees off the downward vertical.
const Vec3 kBelowTip = Vec3(0.3, -0.4, -0.8).normalized();

/// A sphere under the tip of `c`, along kBelowTip, at overlap delta with its end.
Stencil rod_end_stencil(const std::string& name, const Rod& c, double delta, double L) {
  return boundary_stencil(name, c, c.position() + (0.5 * kD + c.radius() - delta) * kBelowTip, L);
}

TEST(RodDerivatives, EndRegimes) {
  HarnessOptions apart;
  apart.must_load = false;
  check_derivatives(rod_end_stencil("rod end separated", kRodWithEnd, -0.01 * kD, kD), apart);
  check_derivatives(rod_end_stencil("rod end touching", kRodWithEnd, 1e-6 * kD, 1e-6 * kD), touching_options());
  check_derivatives(rod_end_stencil("rod end deep", kRodWithEnd, 0.2 * kD, kD));
}

TEST(RodDerivatives, SideJustAboveTheEnd) {
  // 1 % of d above the tip: the side of the rod, the same bits as the rod without end
  auto side = [](const std::string& name, const Rod& c, double delta, double L) {
    const Vec3 above_tip(c.axis().x(), c.axis().y(), kRodWithEnd.bottom() + 0.01 * kD);
    return boundary_stencil(name, c, above_tip + (0.5 * kD + c.radius() - delta) * Vec3(0.6, -0.8, 0), L);
  };
  check_derivatives(side("rod side above the end, touching", kRodWithEnd, 1e-6 * kD, 1e-6 * kD), touching_options());
  check_derivatives(side("rod side above the end, deep", kRodWithEnd, 0.2 * kD, kD));
  const Stencil with_end = side("with an end", kRodWithEnd, 0.05 * kD, kD);
  const Stencil without = side("without", kRod, 0.05 * kD, kD);
  EXPECT_EQ(with_end.energy(with_end.state), without.energy(without.state));
  EXPECT_EQ(with_end.gradient(with_end.state), without.gradient(without.state));
  EXPECT_EQ(with_end.hessian(with_end.state), without.hessian(without.state));
}

TEST(RodDerivatives, EndObjectivityAboutTheAxisDirection) {
  const Mat3 Q = rotation(Vec3(0, 0, 1.3));  // rods are vertical: rotations about z
  const Vec3 t(0.01, -0.02, 0.5);
  const Vec3 tip = Q * kRodWithEnd.position() + t;
  const Rod cm("moved", tip.x(), tip.y(), kRodWithEnd.radius(), tip.z());
  const Stencil a = rod_end_stencil("rod end", kRodWithEnd, 0.05 * kD, kD);
  Stencil b = rod_end_stencil("rod end", cm, 0.05 * kD, kD);
  b.state = moved_state(a.state, Q, t);
  check_objectivity(a, b, Q);
}

TEST(RodDerivatives, TranslateMovesTheEndInAllThreeDirections) {
  const Vec3 d(1e-3, -2e-3, 3e-3);
  Rod with_end = kRodWithEnd, without = kRod;
  with_end.translate(d);
  without.translate(d);
  EXPECT_EQ(with_end.position(), kRodWithEnd.position() + d);
  EXPECT_EQ(with_end.bottom(), kRodWithEnd.bottom() + d.z());
  // along its axis a rod without end is the same rod: only the horizontal part moves it
  EXPECT_EQ(without.position(), kRod.axis() + Vec3(d.x(), d.y(), 0));
  EXPECT_EQ(without.bottom(), -std::numeric_limits<double>::infinity());
}

// ---- friction, quasi-static (Huber) form ----------------------------------------------------

struct FrictionCase {
  StencilState start;  // increment start
  StencilState now;    // current iterate
  Vec3 xi0;
  double Fn;
};

Stencil friction_stencil(const std::string& name, const FrictionCase& c, double smoothing = 0) {
  const double r = 0.5 * kD;
  FrictionIncrement f;
  f.law = {2.0 / 7.0 * 1e5, 0.3, smoothing};
  f.xi0 = c.xi0;
  f.Fn = c.Fn;
  f.anchor = friction_anchor(c.start.x[0], c.start.q[0], r, c.start.x[1], c.start.q[1], r);
  Stencil st;
  st.name = name;
  st.state = c.now;
  st.length = kD;
  st.energy = [=](const StencilState& z) { return friction_qs_energy(f, z.x[0], z.q[0], z.x[1], z.q[1]); };
  st.gradient = [=](const StencilState& z) -> Eigen::VectorXd {
    return friction_qs_gradient(f, z.x[0], z.q[0], z.x[1], z.q[1]);
  };
  st.hessian = [=](const StencilState& z) -> Eigen::MatrixXd {
    return friction_qs_hessian(f, z.x[0], z.q[0], z.x[1], z.q[1]);
  };
  return st;
}

/// Two spheres overlapping by 5 % of d along z, the current iterate moved tangentially by
/// `slide` (x direction, [m]) and rolled slightly, the normal tilted a little.
FrictionCase friction_case(double xi0_x, double slide) {
  const Vec3 a(0, 0, 0), b(0, 0, 0.95 * kD);
  FrictionCase c;
  c.start = {{a, b}, {exp_map(Vec3(0.2, 0.1, -0.3)), exp_map(Vec3(-0.4, 0.3, 0.1))}};
  c.now = c.start;
  c.now.x[1] += Vec3(slide, 0.3 * slide, 0.002 * kD);
  c.now.x[0] += Vec3(-0.2 * slide, 0, 0);
  c.now.q[0] = (exp_map(Vec3(0.01, -0.02, 0.005)) * c.now.q[0]).normalized();
  c.now.q[1] = (exp_map(Vec3(-0.015, 0.01, 0.02)) * c.now.q[1]).normalized();
  c.xi0 = Vec3(xi0_x, 0.2 * xi0_x, 0);
  c.Fn = 1e5 * std::pow(0.05 * kD, 1.5) / std::sqrt(kD);
  return c;
}

double cap(const FrictionCase& c) { return 0.3 * c.Fn / (2.0 / 7.0 * 1e5); }

/// The trial spring of a case at the current iterate [m], and its length over xi_c.
Vec3 trial_spring(const FrictionCase& c) {
  FrictionIncrement f;
  f.law = {2.0 / 7.0 * 1e5, 0.3};
  f.xi0 = c.xi0;
  f.Fn = c.Fn;
  f.anchor = friction_anchor(c.start.x[0], c.start.q[0], 0.5 * kD, c.start.x[1], c.start.q[1], 0.5 * kD);
  return friction_qs_spring(f, c.now.x[0], c.now.q[0], c.now.x[1], c.now.q[1]);
}
double spring_over_cap(const FrictionCase& c) { return trial_spring(c).norm() / cap(c); }

// Each regime is asserted before its derivatives are checked: the contact's trial spring inside
// the cap (stick) or beyond it (slip); on a reversal, moved back against the committed spring,
// still inside the cap or through it to slip the other way.
TEST(FrictionDerivatives, Stick) {
  const double xc = cap(friction_case(0, 0));
  const FrictionCase c = friction_case(0.2 * xc, 0.2 * xc);
  ASSERT_LT(spring_over_cap(c), 1.0);
  check_derivatives(friction_stencil("stick", c));
}

TEST(FrictionDerivatives, Slip) {
  const double xc = cap(friction_case(0, 0));
  const FrictionCase c = friction_case(0.8 * xc, 1.5 * xc);
  ASSERT_GT(spring_over_cap(c), 1.0);
  ASSERT_GT(trial_spring(c).dot(c.xi0), 0.0) << "further the way it was loaded";
  check_derivatives(friction_stencil("slip", c));
}

TEST(FrictionDerivatives, Reversal) {
  const double xc = cap(friction_case(0, 0));
  // spring near the cap one way, motion back: stick while |xi| < xi_c, then slip the other way
  const FrictionCase sticking = friction_case(0.95 * xc, -0.8 * xc), slipping = friction_case(0.95 * xc, -3.0 * xc);
  ASSERT_LT(spring_over_cap(sticking), 1.0);
  ASSERT_LT((trial_spring(sticking) - sticking.xi0).dot(sticking.xi0), 0.0) << "moved back";
  ASSERT_GT(spring_over_cap(slipping), 1.0);
  ASSERT_LT(trial_spring(slipping).dot(slipping.xi0), 0.0) << "the other way";
  check_derivatives(friction_stencil("reversal, sticking", sticking));
  check_derivatives(friction_stencil("reversal, slipping", slipping));
}

TEST(FrictionDerivatives, SmoothedBand) {
  // smoothing 0.2: the C2 band is |xi| in (0.8, 1.2) xi_c
  const double xc = cap(friction_case(0, 0));
  const FrictionCase in_band = friction_case(0.3 * xc, 0.3 * xc), beyond = friction_case(0.8 * xc, 1.5 * xc),
                     reversal = friction_case(1.2 * xc, -0.6 * xc);
  ASSERT_GT(spring_over_cap(in_band), 0.85);
  ASSERT_LT(spring_over_cap(in_band), 1.15);
  ASSERT_GT(spring_over_cap(beyond), 1.25);
  ASSERT_GT(spring_over_cap(reversal), 0.85);
  ASSERT_LT(spring_over_cap(reversal), 1.15);
  check_derivatives(friction_stencil("smoothed, in the band", in_band, 0.2));
  check_derivatives(friction_stencil("smoothed, beyond the band", beyond, 0.2));
  check_derivatives(friction_stencil("smoothed, reversal into the band", reversal, 0.2));
}

TEST(FrictionDerivatives, Objectivity) {
  const double xc = cap(friction_case(0, 0));
  const FrictionCase c = friction_case(0.5 * xc, 1.2 * xc);
  const Mat3 Q = rotation(Vec3(0.7, -1.4, 2.0));
  const Vec3 t(0.05, 0.01, -0.02);
  FrictionCase m = c;
  m.start = moved_state(c.start, Q, t);
  m.now = moved_state(c.now, Q, t);
  m.xi0 = Q * c.xi0;
  check_objectivity(friction_stencil("friction", c), friction_stencil("friction", m), Q);
}

// ---- friction on walls and rods, quasi-static (Huber) form ----------------------------------

/// One sphere on a boundary over an increment: `start` and `now` are the boundary at the
/// increment start and now (it may have moved), the sphere's start pose and current iterate.
template <class B>
struct BoundaryFrictionCase {
  B start, now;
  StencilState sphere_start, sphere_now;
  Vec3 xi0 = Vec3::Zero();
  double Fn = 0;
};

const FrictionLaw kLaw{2.0 / 7.0 * 1e5, 0.3};

template <class B>
FrictionIncrement increment_of(const BoundaryFrictionCase<B>& c) {
  const double r = 0.5 * kD;
  return friction_boundary_increment(kLaw, c.start.contact(c.sphere_start.x[0], r), c.sphere_start.x[0],
                                     c.sphere_start.q[0], r, c.xi0, c.Fn);
}

template <class B>
Stencil boundary_friction_stencil(const std::string& name, const BoundaryFrictionCase<B>& c) {
  const FrictionIncrement f = increment_of(c);
  const Vec3 origin = c.now.contact(c.sphere_now.x[0], 0.5 * kD).origin;
  Stencil st;
  st.name = name;
  st.state = c.sphere_now;
  st.length = kD;
  st.energy = [=](const StencilState& z) { return friction_boundary_energy(f, origin, z.x[0], z.q[0]); };
  st.gradient = [=](const StencilState& z) -> Eigen::VectorXd {
    return friction_boundary_gradient(f, origin, z.x[0], z.q[0]);
  };
  st.hessian = [=](const StencilState& z) -> Eigen::MatrixXd {
    return friction_boundary_hessian(f, origin, z.x[0], z.q[0]);
  };
  return st;
}

const double kFnBoundary = 1e5 * std::pow(0.05 * kD, 1.5) / std::sqrt(2 * kD);
const double kXc = kLaw.mu * kFnBoundary / kLaw.k_t;  // xi_c [m]

/// Sphere sunk 5 % of d into a tilted wall; over the increment the wall moves by `wall_move`
/// (in its plane and slightly along m), the sphere slides by `slide` along the tangent t1 (plus
/// a little along t2 and m) and rolls by ~0.1 xi_c at the contact; the spring xi0 lies along t1
/// (xi_c = 3.7 um here).
BoundaryFrictionCase<Wall> wall_case(double xi0, double slide, const Vec3& wall_move) {
  BoundaryFrictionCase<Wall> c{kTiltedWall, kTiltedWall, {}, {}};
  const Vec3 m = c.start.normal(), t1 = m.unitOrthogonal(), t2 = m.cross(t1);
  c.now.translate(wall_move);
  const double r = 0.5 * kD;
  const Vec3 xs = c.start.point() + (r - 0.05 * kD) * m + 1e-3 * t2;
  c.sphere_start = {{xs}, {exp_map(Vec3(0.2, 0.1, -0.3))}};
  c.sphere_now = c.sphere_start;
  c.sphere_now.x[0] += wall_move + slide * (t1 + 0.3 * t2) + 0.002 * kD * m;
  c.sphere_now.q[0] = (exp_map(Vec3(0.001, -0.002, 0.0005)) * c.sphere_now.q[0]).normalized();  // ~0.1 xi_c
  c.xi0 = xi0 * t1;
  c.Fn = kFnBoundary;
  return c;
}

/// Sphere pressed 5 % of d onto a vertical rod from direction u; over the increment the rod
/// moves horizontally by `rod_move`, the sphere slides by `slide` along the horizontal tangent
/// and half that along z, and rolls by ~0.1 xi_c at the contact; the spring xi0 lies along z
/// and the tangent.
BoundaryFrictionCase<Rod> rod_case(double xi0, double slide, const Vec3& rod_move) {
  BoundaryFrictionCase<Rod> c{kRod, kRod, {}, {}};
  c.now.translate(rod_move);
  const double r = 0.5 * kD;
  const Vec3 u(0.6, -0.8, 0), t = Vec3::UnitZ().cross(u);
  const Vec3 xs = c.start.axis() + Vec3(0, 0, 0.004) + (r + c.start.radius() - 0.05 * kD) * u;
  c.sphere_start = {{xs}, {exp_map(Vec3(0.5, 0, 0))}};
  c.sphere_now = c.sphere_start;
  c.sphere_now.x[0] += Vec3(rod_move.x(), rod_move.y(), 0) + slide * (t + 0.5 * Vec3::UnitZ()) + 0.002 * kD * u;
  c.sphere_now.q[0] = (exp_map(Vec3(-0.0015, 0.001, 0.002)) * c.sphere_now.q[0]).normalized();  // ~0.1 xi_c
  c.xi0 = xi0 * (0.8 * Vec3::UnitZ() + 0.6 * t);
  c.Fn = 1e5 * std::pow(0.05 * kD, 1.5) / std::sqrt(effective_diameter(r, c.start.radius()));
  return c;
}

/// Sphere pressed 5 % of d onto kRodWithEnd along the unit w from the point `above_tip` above
/// the tip (zero and w downward: onto the end; w horizontal: onto the side); over the increment
/// the rod moves by `rod_move`, in all three directions, and the sphere with it, sliding by
/// `slide` along a tangent t1 (plus 0.3 of that along t2 = w x t1 and a little along w), and
/// rolls by ~0.1 xi_c at the contact; the spring xi0 lies along t1.
BoundaryFrictionCase<Rod> rod_with_end_case(double above_tip, const Vec3& w, double xi0, double slide,
                                            const Vec3& rod_move) {
  BoundaryFrictionCase<Rod> c{kRodWithEnd, kRodWithEnd, {}, {}};
  c.now.translate(rod_move);
  const double r = 0.5 * kD;
  const Vec3 t1 = w.unitOrthogonal(), t2 = w.cross(t1);
  const Vec3 xs = c.start.position() + Vec3(0, 0, above_tip) + (r + c.start.radius() - 0.05 * kD) * w;
  c.sphere_start = {{xs}, {exp_map(Vec3(0.5, 0, 0))}};
  c.sphere_now = c.sphere_start;
  c.sphere_now.x[0] += rod_move + slide * (t1 + 0.3 * t2) + 0.002 * kD * w;
  c.sphere_now.q[0] = (exp_map(Vec3(-0.0015, 0.001, 0.002)) * c.sphere_now.q[0]).normalized();  // ~0.1 xi_c
  c.xi0 = xi0 * t1;
  c.Fn = 1e5 * std::pow(0.05 * kD, 1.5) / std::sqrt(effective_diameter(r, c.start.radius()));
  return c;
}

BoundaryFrictionCase<Rod> rod_end_case(double xi0, double slide, const Vec3& rod_move) {
  return rod_with_end_case(0, kBelowTip, xi0, slide, rod_move);
}

/// On the side 5 % of d above the tip.
BoundaryFrictionCase<Rod> rod_side_above_end_case(double xi0, double slide, const Vec3& rod_move) {
  return rod_with_end_case(0.05 * kD, Vec3(0.6, -0.8, 0), xi0, slide, rod_move);
}

template <class B>
bool slipping(const BoundaryFrictionCase<B>& c) {
  return friction_qs_slipping(increment_of(c), c.now.contact(c.sphere_now.x[0], 0.5 * kD).origin, Quat::Identity(),
                              c.sphere_now.x[0], c.sphere_now.q[0]);
}

/// Stick, slip, reversal (sticking, then slipping the other way) and a moving boundary.
template <class B>
void stick_slip_reversal(const std::string& kind, BoundaryFrictionCase<B> (*make)(double, double, const Vec3&),
                         const Vec3& move) {
  const Vec3 still = Vec3::Zero();
  const auto stick = make(0.2 * kXc, 0.2 * kXc, still), slip = make(0.8 * kXc, 1.5 * kXc, still);
  const auto back_stick = make(0.95 * kXc, -0.8 * kXc, still), back_slip = make(0.95 * kXc, -3.0 * kXc, still);
  const auto moving = make(0.5 * kXc, 1.2 * kXc, move);
  EXPECT_FALSE(slipping(stick));
  EXPECT_TRUE(slipping(slip));
  EXPECT_FALSE(slipping(back_stick));
  EXPECT_TRUE(slipping(back_slip));
  EXPECT_TRUE(slipping(moving));
  check_derivatives(boundary_friction_stencil(kind + " stick", stick));
  check_derivatives(boundary_friction_stencil(kind + " slip", slip));
  check_derivatives(boundary_friction_stencil(kind + " reversal, sticking", back_stick));
  check_derivatives(boundary_friction_stencil(kind + " reversal, slipping", back_slip));
  // a moving boundary: its displacement over the increment is part of the slip
  check_derivatives(boundary_friction_stencil("moving " + kind + ", slipping", moving));
}

TEST(WallFrictionDerivatives, StickSlipReversal) {
  stick_slip_reversal<Wall>("wall", wall_case, 3 * kXc * Vec3(0.3, 1.0, -0.2));
}

TEST(RodFrictionDerivatives, StickSlipReversal) {
  stick_slip_reversal<Rod>("rod", rod_case, 3 * kXc * Vec3(1.0, 0.4, 0));
}

TEST(RodFrictionDerivatives, EndStickSlipReversal) {
  stick_slip_reversal<Rod>("rod end", rod_end_case, 3 * kXc * Vec3(1.0, 0.4, -0.8));
}

TEST(RodFrictionDerivatives, SideAboveTheEndStickSlipReversal) {
  stick_slip_reversal<Rod>("rod side above the end", rod_side_above_end_case, 3 * kXc * Vec3(0.3, -0.5, 1.0));
}

/// A sphere carried rigidly with a rod with an end, on its end or on its side, does not slip
/// when the rod moves vertically too: xi = xi0; left behind by the vertical motion, it slips.
TEST(RodFrictionDerivatives, CarriedWithARodWithAnEndNoSlip) {
  const Vec3 move = 5 * kXc * Vec3(0.3, 1.0, -1.0);
  for (auto make : {rod_end_case, rod_side_above_end_case}) {
    BoundaryFrictionCase<Rod> carried = make(0.5 * kXc, 0, move);
    carried.sphere_now = carried.sphere_start;
    carried.sphere_now.x[0] += move;  // exactly the rod's motion, no rolling
    const Stencil c = boundary_friction_stencil("carried by the rod with an end", carried);
    EXPECT_NEAR(c.energy(c.state), 0.5 * kLaw.k_t * carried.xi0.squaredNorm(), 1e-12 * kLaw.k_t * kXc * kXc);
    BoundaryFrictionCase<Rod> behind = carried;
    behind.sphere_now.x[0].z() -= move.z();
    EXPECT_TRUE(slipping(behind));
  }
}

/// A sphere carried rigidly with a moving boundary (no rotation) does not slip: xi = xi0.
TEST(BoundaryFriction, CarriedWithTheBoundaryNoSlip) {
  const Vec3 move = 5 * kXc * Vec3(0.3, 1.0, -0.2);
  auto wc = wall_case(0.5 * kXc, 0, Vec3::Zero());
  wc.now = wc.start;
  wc.now.translate(move);
  wc.sphere_now = wc.sphere_start;
  wc.sphere_now.x[0] += move;
  const Stencil w = boundary_friction_stencil("carried by the wall", wc);
  EXPECT_NEAR(w.energy(w.state), 0.5 * kLaw.k_t * wc.xi0.squaredNorm(), 1e-12 * kLaw.k_t * kXc * kXc);
  auto rc = rod_case(0.5 * kXc, 0, Vec3::Zero());
  rc.now.translate(move);
  rc.sphere_now = rc.sphere_start;
  rc.sphere_now.x[0] += Vec3(move.x(), move.y(), 0);
  const Stencil c = boundary_friction_stencil("carried by the rod", rc);
  EXPECT_NEAR(c.energy(c.state), 0.5 * kLaw.k_t * rc.xi0.squaredNorm(), 1e-12 * kLaw.k_t * kXc * kXc);
  // the same sphere motion with the boundary left behind slips (energy at the linear branch)
  rc.now = rc.start;
  const Stencil left = boundary_friction_stencil("rod left behind", rc);
  EXPECT_GT(left.energy(left.state), 0.5 * kLaw.k_t * kXc * kXc);
}

TEST(WallFrictionDerivatives, Objectivity) {
  const auto c = wall_case(0.5 * kXc, 1.2 * kXc, 2 * kXc * Vec3(0.3, 1.0, -0.2));
  const Mat3 Q = rotation(Vec3(0.7, -1.4, 2.0));
  const Vec3 t(0.05, 0.01, -0.02);
  BoundaryFrictionCase<Wall> m{Wall("start", Q * c.start.point() + t, Q * c.start.normal()),
                               Wall("now", Q * c.now.point() + t, Q * c.now.normal()), {}, {}};
  m.sphere_start = moved_state(c.sphere_start, Q, t);
  m.sphere_now = moved_state(c.sphere_now, Q, t);
  m.xi0 = Q * c.xi0;
  m.Fn = c.Fn;
  check_objectivity(boundary_friction_stencil("wall friction", c), boundary_friction_stencil("wall friction", m), Q);
}

TEST(RodFrictionDerivatives, ObjectivityAboutTheAxisDirection) {
  const auto c = rod_case(0.5 * kXc, 1.2 * kXc, 2 * kXc * Vec3(1.0, 0.4, 0));
  const Mat3 Q = rotation(Vec3(0, 0, 1.3));  // rods are vertical: rotations about z
  const Vec3 t(0.01, -0.02, 0.03);  // xi ~ um: larger coordinates cost digits of xi
  auto moved = [&](const Rod& b) {
    const Vec3 axis = Q * b.axis() + t;
    return Rod(b.name(), axis.x(), axis.y(), b.radius());
  };
  BoundaryFrictionCase<Rod> m{moved(c.start), moved(c.now), {}, {}};
  m.sphere_start = moved_state(c.sphere_start, Q, t);
  m.sphere_now = moved_state(c.sphere_now, Q, t);
  m.xi0 = Q * c.xi0;
  m.Fn = c.Fn;
  check_objectivity(boundary_friction_stencil("rod friction", c), boundary_friction_stencil("rod friction", m), Q);
}

}  // namespace
}  // namespace tangle::test
