// The explicit (history) and quasi-static (Huber incremental potential) friction laws give
// the same force history over many small steps: loading to slip, reversal, slip back; the
// contact normal tilts and the overlap varies along the way, and sphere b rolls. Likewise for
// a sphere on a moving wall, around a moving rod, and on the side and under the end of a rod
// with an end moving horizontally and vertically.
#include <gtest/gtest.h>

#include "models/boundary.hpp"
#include "models/contact_normal.hpp"
#include "models/friction.hpp"
#include "models/rotation.hpp"

namespace tangle {
namespace {

constexpr double kD = 0.45e-3, kR = 0.5 * kD;

struct Pose {
  Vec3 x;
  Quat q;
};

/// Prescribed motion of b on a fixed a at the origin: tangential slide u(t) along (1, 0.2, 0)
/// (0 -> +3 xi_c -> -3 xi_c -> 0), rolling about y, overlap 5 % +- 1 % of d.
Pose path(double t, double xc) {
  double u;
  if (t < 1.0 / 3)
    u = 9 * xc * t;
  else if (t < 5.0 / 6)
    u = 3 * xc - 12 * xc * (t - 1.0 / 3);
  else
    u = -3 * xc + 18 * xc * (t - 5.0 / 6);
  const double gap = kD * (0.95 + 0.01 * std::sin(6 * t));
  return {Vec3(u, 0.2 * u, gap), exp_map(Vec3(0, 0.3 * u / kR, 0))};
}

struct Trace {
  std::vector<Vec3> force;  // on b
  std::vector<double> cap;  // mu F_n
};

TEST(FrictionLaws, ExplicitAndQuasiStaticAgreeOverSmallSteps) {
  const NormalLaw normal = normal_law("hertz", 1e5);
  const FrictionLaw law{2.0 / 7.0 * 1e5, 0.3};
  const double fn0 = normal.force(0.05 * kD, kD), xc = law.mu * fn0 / law.k_t;
  const int steps = 3000;
  const double dt = 1e-6;
  const Pose a{Vec3::Zero(), Quat::Identity()};

  auto normal_force = [&](const Pose& b) { return normal.force(sphere_overlap(a.x, kR, b.x, kR), kD); };

  // explicit law
  Trace ex;
  Vec3 xi = Vec3::Zero();
  Pose prev = path(0, xc);
  for (int k = 1; k <= steps; ++k) {
    const Pose b = path(double(k) / steps, xc);
    const Vec3 vb = (b.x - prev.x) / dt;
    const Vec3 wb = log_map(QuatT<double>::from(b.q) * QuatT<double>::from(prev.q).conj()) / dt;
    const Vec3 du = friction_slip_increment(a.x, Vec3::Zero(), Vec3::Zero(), kR, b.x, vb, wb, kR, dt);
    const double fn = normal_force(b);
    xi = friction_update(law, xi, prev.x.normalized(), b.x.normalized(), du, fn);
    ex.force.push_back(friction_loads(law, xi, a.x, kR, b.x, kR).segment<3>(6));
    ex.cap.push_back(law.mu * fn);
    prev = b;
  }

  // quasi-static law, increments of `stride` steps
  auto quasi_static = [&](int stride) {
    Trace qs;
    Vec3 xi0 = Vec3::Zero();
    Pose start = path(0, xc);
    for (int k = stride; k <= steps; k += stride) {
      const Pose b = path(double(k) / steps, xc);
      FrictionIncrement f;
      f.law = law;
      f.xi0 = xi0;
      f.Fn = normal_force(b);  // converged lag
      f.anchor = friction_anchor(a.x, a.q, kR, start.x, start.q, kR);
      qs.force.push_back(-friction_qs_gradient(f, a.x, a.q, b.x, b.q).segment<3>(6));
      xi0 = friction_qs_committed(f, a.x, a.q, b.x, b.q);
      start = b;
    }
    return qs;
  };

  // the history does stick, slip and reverse
  int slipping = 0;
  for (int k = 0; k < steps; ++k) slipping += ex.force[k].norm() > (1 - 1e-9) * ex.cap[k];
  EXPECT_GT(slipping, steps / 3);
  EXPECT_LT(slipping, 3 * steps / 4);
  EXPECT_LT(ex.force[steps / 3].x(), -0.9 * ex.cap[steps / 3]);          // slipping forward: F_b opposes
  EXPECT_GT(ex.force[5 * steps / 6 - 1].x(), 0.9 * ex.cap[5 * steps / 6 - 1]);  // after reversal

  const Trace qs1 = quasi_static(1);
  double worst = 0;
  for (int k = 0; k < steps; ++k) worst = std::max(worst, (qs1.force[k] - ex.force[k]).norm() / ex.cap[k]);
  RecordProperty("worst_relative_difference_1", std::to_string(worst));
  EXPECT_LT(worst, 1e-4) << "one step per increment";

  const int stride = 10;
  const Trace qs10 = quasi_static(stride);
  double worst10 = 0;
  for (std::size_t m = 0; m < qs10.force.size(); ++m) {
    const int k = static_cast<int>((m + 1) * stride) - 1;
    worst10 = std::max(worst10, (qs10.force[m] - ex.force[k]).norm() / ex.cap[k]);
  }
  RecordProperty("worst_relative_difference_10", std::to_string(worst10));
  EXPECT_LT(worst10, 2e-3) << "ten steps per increment";
}

TEST(FrictionLaws, ExplicitUpdateRotatesWithTheFrameAndCaps) {
  const FrictionLaw law{1e4, 0.5};
  const Vec3 n_old = Vec3::UnitZ(), n_new = Vec3(0.3, 0, 1).normalized();
  const Vec3 xi = friction_update(law, Vec3(1e-6, 0, 0), n_old, n_new, Vec3::Zero(), 1.0);
  EXPECT_NEAR(xi.dot(n_new), 0, 1e-20);
  EXPECT_NEAR(xi.norm(), 1e-6, 1e-20);
  const Vec3 capped = friction_update(law, Vec3::Zero(), n_old, n_old, Vec3(1e-3, 0, 0), 1.0);
  EXPECT_NEAR(law.k_t * capped.norm(), 0.5, 1e-14);
}

TEST(FrictionLaws, StickSlipQueryAndCommittedSpring) {
  FrictionIncrement f;
  f.law = {1e4, 0.5};
  f.Fn = 1.0;  // xi_c = 5e-5 m
  const Vec3 xa = Vec3::Zero(), xb(0, 0, 0.9 * kD);
  f.anchor = friction_anchor(xa, Quat::Identity(), kR, xb, Quat::Identity(), kR);
  const Vec3 small(2e-5, 0, 0), large(2e-4, 0, 0);
  EXPECT_FALSE(friction_qs_slipping(f, xa, Quat::Identity(), xb + small, Quat::Identity()));
  EXPECT_TRUE(friction_qs_slipping(f, xa, Quat::Identity(), xb + large, Quat::Identity()));
  EXPECT_NEAR(friction_qs_committed(f, xa, Quat::Identity(), xb + large, Quat::Identity()).norm(), 5e-5, 1e-12);
}

TEST(FrictionLaws, SmoothedPotentialIsC2AndKeepsTheCap) {
  // a sphere sliding by s along x on the plane z = 0 (normal fixed): |xi| = s, and the radial
  // stiffness d^2 psi / ds^2 is the xx entry of the Hessian
  BoundaryContact plane;
  plane.projector = Vec3::UnitZ() * Vec3::UnitZ().transpose();
  plane.delta = 0.05 * kD;
  const Vec3 xs(0, 0, kR - plane.delta);
  const FrictionLaw law{1e4, 0.5, 0.1};  // F_n = 1 N: xi_c = 5e-5 m, band (4.5e-5, 5.5e-5) m
  const FrictionIncrement f = friction_boundary_increment(law, plane, xs, Quat::Identity(), kR, Vec3::Zero(), 1.0);
  FrictionIncrement bare = f;
  bare.law.smoothing = 0;
  const double xc = 5e-5, h = 0.1 * xc;
  auto at = [&](double s) { return Vec3(xs + Vec3(s, 0, 0)); };
  auto force = [&](const FrictionIncrement& g, double s) {
    return friction_boundary_gradient(g, Vec3::Zero(), at(s), Quat::Identity())[0];
  };
  auto stiffness = [&](const FrictionIncrement& g, double s) {
    return friction_boundary_hessian(g, Vec3::Zero(), at(s), Quat::Identity())(0, 0);
  };
  EXPECT_NEAR(force(f, xc - h), 1e4 * (xc - h), 1e-12);  // meets the spring ...
  EXPECT_NEAR(force(f, xc + h), 0.5, 1e-12);             // ... and the cap
  EXPECT_NEAR(force(f, xc), 1e4 * (xc - h / 4), 1e-12);  // k_t (xi_c - h/4) mid-band
  for (double s = 0; s < 3 * xc; s += 1e-7) ASSERT_LE(force(f, s), 0.5 * (1 + 1e-12)) << "s = " << s;
  const double ds = 1e-9;  // curvature continuous at both edges; the bare kink jumps by k_t
  EXPECT_NEAR(stiffness(f, xc - h - ds), stiffness(f, xc - h + ds), 1e4 * ds / h * 1.01);
  EXPECT_NEAR(stiffness(f, xc + h - ds), stiffness(f, xc + h + ds), 1e4 * ds / h * 1.01);
  EXPECT_NEAR(stiffness(bare, xc - ds) - stiffness(bare, xc + ds), 1e4, 1e-6);
  // the energy is continuous through the band and its slope is the force
  auto energy = [&](double s) { return friction_boundary_energy(f, Vec3::Zero(), at(s), Quat::Identity()); };
  for (double s : {xc - h, xc, xc + h, 2 * xc})
    EXPECT_NEAR((energy(s + ds) - energy(s - ds)) / (2 * ds), force(f, s), 1e-6) << "s = " << s;
  // the committed spring is the elastic part, force / k_t
  EXPECT_NEAR(friction_boundary_committed(f, Vec3::Zero(), at(2 * xc), Quat::Identity()).norm(), xc, 1e-15);
  EXPECT_NEAR(friction_boundary_committed(f, Vec3::Zero(), at(xc), Quat::Identity()).norm(), xc - h / 4, 1e-15);
  EXPECT_NEAR(friction_boundary_committed(f, Vec3::Zero(), at(0.5 * xc), Quat::Identity()).norm(), 0.5 * xc, 1e-15);
}

// ---- a sphere on a moving boundary -----------------------------------------------------------

/// Slide profile 0 -> +3 xi_c -> -3 xi_c -> 0 over t in [0, 1].
double slide(double t, double xc) {
  if (t < 1.0 / 3) return 9 * xc * t;
  if (t < 5.0 / 6) return 3 * xc - 12 * xc * (t - 1.0 / 3);
  return -3 * xc + 18 * xc * (t - 5.0 / 6);
}

/// Tilted wall translating in its plane (and a little along m); the sphere follows it, slides
/// along t1 + 0.2 t2 relative to it, rolls, and its overlap varies by +-20 %.
Wall wall_at(double t, double xc) {
  return Wall("wall", Vec3(1e-3, 2e-3, 0) + t * 20 * xc * Vec3(1, 0.5, 0.1), Vec3(0.2, -0.3, 0.9));
}
Pose on_wall(double t, double xc) {
  const Wall w = wall_at(t, xc);
  const Vec3 t1 = w.normal().unitOrthogonal(), t2 = w.normal().cross(t1);
  const double u = slide(t, xc);
  const double delta = 0.05 * kD * (1 + 0.2 * std::sin(6 * t));
  return {w.point() + (kR - delta) * w.normal() + u * (t1 + 0.2 * t2),
          exp_map(Vec3(0.3 * u / kR, -0.1 * u / kR, 0.05 * t))};
}

/// Rod translating in x, and one with an end translating in x and down; the sphere, 1 mm
/// above the tip of the one with an end, rolls 0.3 rad around it (so the normal turns by 0.3
/// rad; the spin ignores the overlap, which leaves a horizontal slip of about xi_c), slides up
/// and down along it and rolls about a horizontal axis; overlap varies by +-20 %.
Rod rod_at(double t, double xc) { return Rod("rod", 2e-3 + t * 20 * xc, -1e-3, 0.5e-3); }
Rod rod_with_end_at(double t, double xc) { return Rod("rod", 2e-3 + t * 20 * xc, -1e-3, 0.5e-3, -1e-3 - t * 10 * xc); }
template <Rod (*at)(double, double)>
Pose around_rod(double t, double xc) {
  const Rod c = at(t, xc);
  const double phi = 0.3 * t, delta = 0.05 * kD * (1 + 0.2 * std::sin(6 * t));
  const Vec3 u(std::cos(phi), std::sin(phi), 0);
  const double spin = phi * (kR + c.radius()) / kR;  // rolling on the rod: omega_z = phi' rho / r
  return {c.position() + Vec3(0, 0, 1e-3 + slide(t, xc)) + (kR + c.radius() - delta) * u,
          exp_map(Vec3(0, 0, spin)) * exp_map(Vec3(0.2 * slide(t, xc) / kR, 0, 0))};
}

/// Under the end of the rod with an end: the sphere rolls 0.3 rad along a meridian of the end
/// (so the normal turns by 0.3 rad; the roll ignores the overlap, which leaves a slip of about
/// xi_c), slides sideways to and fro across it; overlap varies by +-20 %.
Pose under_rod_end(double t, double xc) {
  const Rod c = rod_with_end_at(t, xc);
  const double theta = 0.4 + 0.3 * t, delta = 0.05 * kD * (1 + 0.2 * std::sin(6 * t));
  const double reach = kR + c.radius() - delta, phi = slide(t, xc) / (reach * std::sin(theta));
  const Vec3 w(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), -std::cos(theta));
  const double roll = -theta * (kR + c.radius()) / kR;  // rolling on the end: omega = -theta' (r + R_c) / r e_y
  return {c.position() + reach * w, exp_map(Vec3(0, roll, 0))};
}

/// Explicit law step by step vs the quasi-static law over increments of 1 and 10 steps: the
/// largest force difference relative to mu F_n must stay below tol1 and tol10.
template <class B>
void boundary_laws_agree(const char* what, B (*at)(double, double), Pose (*path)(double, double), double d_eff,
                         double tol1, double tol10) {
  auto contact = [](const B& b, const Vec3& x, double r) { return b.contact(x, r); };
  SCOPED_TRACE(what);
  const NormalLaw normal = normal_law("hertz", 1e5);
  const FrictionLaw law{2.0 / 7.0 * 1e5, 0.3};
  const double xc = law.mu * normal.force(0.05 * kD, d_eff) / law.k_t;
  const int steps = 3000;
  const double dt = 1e-6;

  // explicit law
  Trace ex;
  Vec3 xi = Vec3::Zero();
  Pose prev = path(0, xc);
  B prev_b = at(0, xc);
  Vec3 n_old = contact(prev_b, prev.x, kR).n;
  for (int k = 1; k <= steps; ++k) {
    const double t = double(k) / steps;
    const Pose p = path(t, xc);
    B b = at(t, xc);
    const Vec3 vb = (contact(b, p.x, kR).origin - contact(prev_b, p.x, kR).origin) / dt;
    b.velocity = vb;
    const BoundaryContact c = contact(b, p.x, kR);
    const Vec3 v = (p.x - prev.x) / dt;
    const Vec3 w = log_map(QuatT<double>::from(p.q) * QuatT<double>::from(prev.q).conj()) / dt;
    const double fn = normal.force(c.delta, d_eff);
    xi = friction_update(law, xi, n_old, c.n, friction_boundary_slip(c, v, w, kR, dt), fn);
    ex.force.push_back(friction_boundary_loads(law, xi, c, kR).head<3>());
    ex.cap.push_back(law.mu * fn);
    prev = p;
    prev_b = b;
    n_old = c.n;
  }
  int slipping = 0;
  for (int k = 0; k < steps; ++k) slipping += ex.force[k].norm() > (1 - 1e-9) * ex.cap[k];
  EXPECT_GT(slipping, steps / 4);
  EXPECT_LT(slipping, 3 * steps / 4);

  // quasi-static law, increments of `stride` steps
  for (int stride : {1, 10}) {
    Vec3 xi0 = Vec3::Zero();
    Pose start = path(0, xc);
    B start_b = at(0, xc);
    double worst = 0;
    for (int k = stride; k <= steps; k += stride) {
      const double t = double(k) / steps;
      const Pose p = path(t, xc);
      const B b = at(t, xc);
      const BoundaryContact c = contact(b, p.x, kR);
      const FrictionIncrement f = friction_boundary_increment(law, contact(start_b, start.x, kR), start.x, start.q, kR,
                                                              xi0, normal.force(c.delta, d_eff));
      const Vec3 force = -friction_boundary_gradient(f, c.origin, p.x, p.q).head<3>();
      worst = std::max(worst, (force - ex.force[k - 1]).norm() / ex.cap[k - 1]);
      xi0 = friction_boundary_committed(f, c.origin, p.x, p.q);
      start = p;
      start_b = b;
    }
    ::testing::Test::RecordProperty(std::string(what) + "_worst_relative_difference_" + std::to_string(stride), std::to_string(worst));
    EXPECT_LT(worst, stride == 1 ? tol1 : tol10) << stride << " steps per increment";
  }
}

TEST(FrictionLaws, ExplicitAndQuasiStaticAgreeOnAMovingWall) {
  boundary_laws_agree<Wall>("wall", wall_at, on_wall, 2 * kD, 1e-4, 2e-3);
}

TEST(FrictionLaws, ExplicitAndQuasiStaticAgreeAroundAMovingRod) {
  // The normal turns by 1e-3 rad per 10-step increment while the contact slips across it: the
  // increment's slip, summed in the world frame, then differs in direction from the step-by-
  // step transport at first order in that angle.
  boundary_laws_agree<Rod>("rod", rod_at, around_rod<rod_at>, effective_diameter(kR, 0.5e-3), 2e-4, 5e-3);
  // A rod with an end moving down as well: on its side, and under its end (where the normal
  // turns in a vertical plane).
  boundary_laws_agree<Rod>("rod with an end, side", rod_with_end_at, around_rod<rod_with_end_at>,
                           effective_diameter(kR, 0.5e-3), 2e-4, 5e-3);
  boundary_laws_agree<Rod>("rod end", rod_with_end_at, under_rod_end, effective_diameter(kR, 0.5e-3), 2e-4, 5e-3);
}

}  // namespace
}  // namespace tangle
