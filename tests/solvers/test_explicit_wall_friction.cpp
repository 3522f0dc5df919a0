// Explicit path, friction on a wall: a sphere on a plane whose normal is tilted by alpha from
// the vertical, under gravity, mu = 0.3 (static = dynamic), Hooke contact.
//
// Physics. Sliding needs tan(alpha) > mu. A free solid sphere (I = 2/5 m r^2) rolls instead:
// rolling without slip needs the friction force F = (2/7) m g sin(alpha) <= mu m g cos(alpha),
// i.e. tan(alpha) <= 7/2 mu, and accelerates at (5/7) g sin(alpha). So the sliding threshold
// is tested with rolling blocked by a rotational inertia 10^12 times the solid sphere's (the
// friction torque then spins it up 10^12 times slower), and rolling is tested with the true
// inertia below and above 7/2 mu.
//
// One sphere, r = 0.5 mm, m = 1 mg, K_n = 1000 N/m (Hooke), k_t = 2/7 K_n: the stable step is
// about 1e-5 s, and the sphere starts at rest at its static overlap m g cos(alpha) / K_n.
#include <gtest/gtest.h>

#include <cmath>

#include "models/model.hpp"
#include "solvers/explicit_solver.hpp"

namespace tangle {
namespace {

constexpr double kR = 0.5e-3, kMass = 1e-6, kKn = 1e3, kMu = 0.3, kG = 9.81;
constexpr double kKt = 2.0 / 7.0 * kKn;
constexpr double kDeg = M_PI / 180;

struct Ramp {
  System system;
  SceneSpec scene;
  Vec3 normal, downhill;  // m = (sin a, 0, cos a); downhill = (cos a, 0, -sin a)
  Vec3 x0;
};

/// The sphere at rest on the plane through the origin, rotational inertia `inertia_factor`
/// times 2/5 m r^2.
Ramp ramp(double alpha, double inertia_factor) {
  Ramp r;
  r.normal = Vec3(std::sin(alpha), 0, std::cos(alpha));
  r.downhill = Vec3(std::cos(alpha), 0, -std::sin(alpha));
  SceneSpec& sc = r.scene;
  sc.source = "<test>";
  sc.contact.law = ContactSpec::Law::Hooke;
  sc.contact.normal_stiffness = kKn;
  sc.contact.tangential_ratio = kKt / kKn;
  sc.contact.friction = kMu;
  sc.contact.restitution = 0.5;
  sc.gravity = Vec3(0, 0, -kG);
  sc.walls.push_back({"ramp", Vec3::Zero(), r.normal});
  System& sys = r.system;
  sys.spheres.resize(1);
  Particle p;
  p.name = "ball";
  p.first_sphere = 0;
  p.sphere_count = 1;
  sys.particles.push_back(p);
  sys.spheres.radius[0] = kR;
  sys.spheres.mass[0] = kMass;
  sys.spheres.inertia[0] = inertia_factor * 0.4 * kMass * kR * kR;
  sys.spheres.particle[0] = 0;
  const double delta = kMass * kG * std::cos(alpha) / kKn;  // static overlap
  r.x0 = (kR - delta) * r.normal;
  sys.spheres.x[0] = r.x0;
  sys.exclusions.finalize();
  return r;
}

/// Spring stretch at the Coulomb cap, xi_c = mu m g cos(alpha) / k_t [m] (about 1e-8 m here).
double cap_stretch(double alpha) { return kMu * kMass * kG * std::cos(alpha) / kKt; }

/// Runs to time t_end; returns the downhill displacement at each of `samples` equal times.
struct Trajectory {
  std::vector<double> t, s;   // time, downhill displacement
  double max_abs_s = 0;       // over every step
};
Trajectory run(Ramp& r, ExplicitSolver& solver, double t_end, int samples) {
  Trajectory out;
  const Spheres& sp = r.system.spheres;
  for (int k = 1; k <= samples; ++k) {
    while (solver.time() < t_end * k / samples) {
      solver.step();
      out.max_abs_s = std::max(out.max_abs_s, std::abs((sp.x[0] - r.x0).dot(r.downhill)));
    }
    out.t.push_back(solver.time());
    out.s.push_back((sp.x[0] - r.x0).dot(r.downhill));
  }
  return out;
}

/// Acceleration from the three samples of u (exact for uniform acceleration; the integrator is
/// exact for it too), recorded as a ratio to `expected` and checked within 2 %.
void expect_acceleration(const Trajectory& u, double expected) {
  ASSERT_EQ(u.t.size(), 3u);
  const double h1 = u.t[1] - u.t[0], h2 = u.t[2] - u.t[1];
  const double a = 2 * ((u.s[2] - u.s[1]) / h2 - (u.s[1] - u.s[0]) / h1) / (h1 + h2);
  ::testing::Test::RecordProperty("acceleration_ratio", std::to_string(a / expected));
  EXPECT_NEAR(a, expected, 0.02 * expected);
}

// Stick, 2 degrees below atan(mu), rolling blocked. From rest the spring (undamped in the
// tangent plane) would overshoot to 2 xi_eq, xi_eq = m g sin(alpha)/k_t = rho xi_c with
// rho = tan(alpha)/mu = 0.874 > 1/2, so the contact slips once: it reaches the cap at
// s = xi_c, then decelerates at g (mu cos - sin) and stops after a further slip of
// xi_c (2 rho - 1) / (2 (1 - rho)) = 2.97 xi_c; from then on it sticks, the spring oscillating
// between xi_c and (2 rho - 1) xi_c. Asserted: the peak of |s| over the whole run within
// [3.5, 4.5] xi_c (predicted 1 + 2.97 = 3.97 xi_c, measured 3.98), a spread of s below 0.3 xi_c
// over the last half (predicted 2 (1 - rho) xi_c = 0.25 xi_c, measured 0.251), the final
// spring inside the cap and F_n = m g cos(alpha). (With a merely large inertia, 10^6 times,
// the sphere would still roll at g sin(alpha) / (1 + 4e5) and creep by about one xi_c in
// 0.05 s: the block must be much stronger at this scale.)
TEST(ExplicitWallFriction, SphereStaysPutBelowTheFrictionAngle) {
  const double alpha = std::atan(kMu) - 2 * kDeg;
  Ramp r = ramp(alpha, 1e12);
  Model model(r.system, r.scene);
  ASSERT_TRUE(model.has_term("friction"));
  ExplicitSolver solver(r.system, model, {}, ExplicitOptions{});
  const Trajectory u = run(r, solver, 0.05, 40);
  const double xc = cap_stretch(alpha);
  RecordProperty("max_displacement_over_xi_c", std::to_string(u.max_abs_s / xc));
  EXPECT_LE(u.max_abs_s, 4.5 * xc);
  EXPECT_GE(u.max_abs_s, 3.5 * xc) << "the contact slips once after the release";
  double lo = 1e300, hi = -1e300;
  for (std::size_t k = u.s.size() / 2; k < u.s.size(); ++k) {
    lo = std::min(lo, u.s[k]);
    hi = std::max(hi, u.s[k]);
  }
  RecordProperty("late_spread_over_xi_c", std::to_string((hi - lo) / xc));
  EXPECT_LE(hi - lo, 0.3 * xc);
  const BoundaryHistory& h = model.boundary_friction().walls;
  ASSERT_EQ(h.xi.size(), 1u);
  EXPECT_LT(kKt * h.xi[0].norm(), kMu * h.fn[0]);
  EXPECT_NEAR(h.fn[0], kMass * kG * std::cos(alpha), 1e-3 * kMass * kG);
}

// Slide, 2 degrees above atan(mu), rolling blocked: uniform acceleration g (sin - mu cos)
// (0.036 g here), measured from the displacement at 1/3, 2/3 and 3/3 of 0.1 s, within 2 %
// (measured: equal to 6 digits); the sphere hardly turns (|omega| r below 1e-4 of the speed).
TEST(ExplicitWallFriction, SphereSlidesAboveTheFrictionAngle) {
  const double alpha = std::atan(kMu) + 2 * kDeg;
  Ramp r = ramp(alpha, 1e12);
  Model model(r.system, r.scene);
  ExplicitSolver solver(r.system, model, {}, ExplicitOptions{});
  const Trajectory u = run(r, solver, 0.1, 3);
  expect_acceleration(u, kG * (std::sin(alpha) - kMu * std::cos(alpha)));
  const Spheres& s = r.system.spheres;
  EXPECT_LT(s.omega[0].norm() * kR, 1e-4 * s.v[0].norm());
  EXPECT_GT(u.s.back(), 1e3 * cap_stretch(alpha)) << "a real slide, not a spring stretch";
}

/// Speed of the sphere's contact point, v + omega x (-(r - delta/2) m) (delta ~ 1e-8 m: r).
double contact_point_speed(const Ramp& r) {
  const Spheres& s = r.system.spheres;
  return (s.v[0] + s.omega[0].cross(-kR * r.normal)).norm();
}

// Free solid sphere at 25 degrees (tan = 0.47 < 7/2 mu = 1.05, and above atan(mu), so a
// blocked sphere would slide): it rolls without slipping, acceleration (5/7) g sin(alpha)
// within 2 %, contact point speed below 1 % of the centre's speed. (The undamped tangential
// spring oscillates by about 4e-9 m, a slip speed of order 1e-4 m/s against 0.3 m/s.)
TEST(ExplicitWallFriction, FreeSphereRollsWithoutSlidingBelowTheRollingThreshold) {
  const double alpha = 25 * kDeg;
  ASSERT_LT(std::tan(alpha), 3.5 * kMu);
  Ramp r = ramp(alpha, 1.0);
  Model model(r.system, r.scene);
  ExplicitSolver solver(r.system, model, {}, ExplicitOptions{});
  const Trajectory u = run(r, solver, 0.1, 3);
  expect_acceleration(u, 5.0 / 7.0 * kG * std::sin(alpha));
  const double v = r.system.spheres.v[0].norm();
  RecordProperty("slip_over_speed", std::to_string(contact_point_speed(r) / v));
  EXPECT_LT(contact_point_speed(r), 1e-2 * v);
  const BoundaryHistory& h = model.boundary_friction().walls;
  EXPECT_LT(kKt * h.xi[0].norm(), kMu * h.fn[0]) << "rolling: the contact sticks";
}

// Free solid sphere at 50 degrees (tan = 1.19 > 7/2 mu): it slides while spinning up, the
// centre at g (sin - mu cos), the spin at (5/2) mu g cos(alpha) / r (torque mu m g cos r over
// 2/5 m r^2), each within 2 %.
TEST(ExplicitWallFriction, FreeSphereSlidesAndSpinsAboveTheRollingThreshold) {
  const double alpha = 50 * kDeg;
  ASSERT_GT(std::tan(alpha), 3.5 * kMu);
  Ramp r = ramp(alpha, 1.0);
  Model model(r.system, r.scene);
  ExplicitSolver solver(r.system, model, {}, ExplicitOptions{});
  const double t_end = 0.05;
  const Trajectory u = run(r, solver, t_end, 3);
  expect_acceleration(u, kG * (std::sin(alpha) - kMu * std::cos(alpha)));
  const Vec3 axis = r.normal.cross(r.downhill);  // rolling downhill spins about m x downhill
  const double spin_rate = r.system.spheres.omega[0].dot(axis) / solver.time();
  const double expected_spin = 2.5 * kMu * kG * std::cos(alpha) / kR;
  RecordProperty("spin_rate_ratio", std::to_string(spin_rate / expected_spin));
  EXPECT_NEAR(spin_rate, expected_spin, 0.02 * expected_spin);
  EXPECT_GT(contact_point_speed(r), 0.1 * r.system.spheres.v[0].norm()) << "it must still be sliding";
}

}  // namespace
}  // namespace tangle
