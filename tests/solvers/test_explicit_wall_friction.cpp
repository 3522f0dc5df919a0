// Explicit path, friction on a wall: a sphere on a plane whose normal is tilted by alpha from
// the vertical, under gravity, mu = 0.3 (static = dynamic), Hooke contact
// (validation/analytic_benchmarks.hpp run_ramp).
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

#include "tests/validation/expect_benchmark.hpp"
#include "validation/analytic_benchmarks.hpp"

namespace tangle {
namespace {

using validation::RampOptions;
using validation::RampResult;

constexpr double kDeg = M_PI / 180;

/// Expects the acceleration through the three samples of the run within 2 % of `expected`,
/// recording the ratio.
void expect_acceleration(const RampResult& u, double expected) {
  const double a = validation::uniform_acceleration(u);
  ::testing::Test::RecordProperty("acceleration_ratio", std::to_string(a / expected));
  EXPECT_NEAR(a, expected, 0.02 * expected);
}

/// Free solid sphere (true rotational inertia) at tilt alpha, run for `duration` with 3 samples.
RampResult free_sphere(double alpha, double duration) {
  RampOptions o;
  o.tilt = alpha;
  o.duration = duration;
  return validation::run_ramp(o);
}

// Stick, 2 degrees below atan(mu), rolling blocked: the peak of |s| over the whole run within
// 1 % of the one-slip prediction (analytic_benchmarks.hpp sticking_below_friction_angle), a
// spread of s below 0.3 xi_c over the last half (predicted 2 (1 - rho) xi_c), the final spring
// inside the cap and F_n = m g cos(alpha). (With a
// merely large inertia, 10^6 times, the sphere would still roll at g sin(alpha) / (1 + 4e5) and
// creep by about one xi_c in 0.05 s: the block must be much stronger at this scale.)
TEST(ExplicitWallFriction, SphereStaysPutBelowTheFrictionAngle) {
  const validation::RampBenchmark stick = validation::sticking_below_friction_angle(2);
  const RampResult& u = stick.run;
  const double xc = u.cap_stretch;
  RecordProperty("max_displacement_over_xi_c", std::to_string(u.max_abs_displacement / xc));
  test::expect_within_tolerance(stick.benchmark);
  double lo = 1e300, hi = -1e300;
  for (std::size_t k = u.s.size() / 2; k < u.s.size(); ++k) {
    lo = std::min(lo, u.s[k]);
    hi = std::max(hi, u.s[k]);
  }
  RecordProperty("late_spread_over_xi_c", std::to_string((hi - lo) / xc));
  EXPECT_LE(hi - lo, 0.3 * xc);
  const RampOptions o;
  EXPECT_LT(u.spring_force, o.friction * u.normal_force);
  EXPECT_NEAR(u.normal_force, o.mass * o.gravity * u.normal.z(), 1e-3 * o.mass * o.gravity);
}

// Slide, 2 degrees above atan(mu), rolling blocked: uniform acceleration g (sin - mu cos)
// (0.036 g here) within 1e-6 (the integrator is exact for it); the sphere
// hardly turns (|omega| r below 1e-4 of the speed).
TEST(ExplicitWallFriction, SphereSlidesAboveTheFrictionAngle) {
  const validation::RampBenchmark slide = validation::sliding_above_friction_angle(2);
  const RampResult& u = slide.run;
  RecordProperty("acceleration_ratio", std::to_string(slide.benchmark.value / slide.benchmark.reference));
  test::expect_within_tolerance(slide.benchmark);
  EXPECT_LT(u.spin.norm() * RampOptions{}.radius, 1e-4 * u.velocity.norm());
  EXPECT_GT(u.s.back(), 1e3 * u.cap_stretch) << "a real slide, not a spring stretch";
}

// Free solid sphere at 25 degrees (tan = 0.47 < 7/2 mu = 1.05, and above atan(mu), so a
// blocked sphere would slide): it rolls without slipping, acceleration (5/7) g sin(alpha)
// within 2 %, contact point speed below 1 % of the centre's speed. (The undamped tangential
// spring oscillates by about 4e-9 m, a slip speed of order 1e-4 m/s against 0.3 m/s.)
TEST(ExplicitWallFriction, FreeSphereRollsWithoutSlidingBelowTheRollingThreshold) {
  const RampOptions o;
  const double alpha = 25 * kDeg;
  ASSERT_LT(std::tan(alpha), 3.5 * o.friction);
  const RampResult u = free_sphere(alpha, 0.1);
  expect_acceleration(u, 5.0 / 7.0 * o.gravity * std::sin(alpha));
  const double v = u.velocity.norm();
  RecordProperty("slip_over_speed", std::to_string(u.contact_point_speed / v));
  EXPECT_LT(u.contact_point_speed, 1e-2 * v);
  EXPECT_LT(u.spring_force, o.friction * u.normal_force) << "rolling: the contact sticks";
}

// Free solid sphere at 50 degrees (tan = 1.19 > 7/2 mu): it slides while spinning up, the
// centre at g (sin - mu cos), the spin at (5/2) mu g cos(alpha) / r (torque mu m g cos r over
// 2/5 m r^2), each within 2 %.
TEST(ExplicitWallFriction, FreeSphereSlidesAndSpinsAboveTheRollingThreshold) {
  const RampOptions o;
  const double alpha = 50 * kDeg;
  ASSERT_GT(std::tan(alpha), 3.5 * o.friction);
  const RampResult u = free_sphere(alpha, 0.05);
  expect_acceleration(u, o.gravity * (std::sin(alpha) - o.friction * std::cos(alpha)));
  const Vec3 axis = u.normal.cross(u.downhill);  // rolling downhill spins about m x downhill
  const double spin_rate = u.spin.dot(axis) / u.time;
  const double expected_spin = 2.5 * o.friction * o.gravity * std::cos(alpha) / o.radius;
  RecordProperty("spin_rate_ratio", std::to_string(spin_rate / expected_spin));
  EXPECT_NEAR(spin_rate, expected_spin, 0.02 * expected_spin);
  EXPECT_GT(u.contact_point_speed, 0.1 * u.velocity.norm()) << "it must still be sliding";
}

}  // namespace
}  // namespace tangle
