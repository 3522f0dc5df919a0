#include "protocols/pair_layout.hpp"

#include <algorithm>
#include <cmath>

#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle {

double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  // Minimise |p0 + s u - q0 - t v|^2 over [0,1]^2 by exact block-coordinate descent
  // (a convex quadratic: it converges to the minimum), started from the unconstrained one.
  const Vec3 u = p1 - p0, v = q1 - q0, w0 = p0 - q0;
  const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w0), e = v.dot(w0);
  TANGLE_CHECK(a > 0 && c > 0, "segment_distance needs segments of non-zero length");
  const double denom = a * c - b * b;
  double s = denom > 1e-12 * a * c ? std::clamp((b * e - c * d) / denom, 0.0, 1.0) : 0.0;
  double t = std::clamp((b * s + e) / c, 0.0, 1.0);
  for (int it = 0; it < 100; ++it) {
    const double s_new = std::clamp((b * t - d) / a, 0.0, 1.0);
    const double t_new = std::clamp((b * s_new + e) / c, 0.0, 1.0);
    const bool settled = std::abs(s_new - s) < 1e-15 && std::abs(t_new - t) < 1e-15;
    s = s_new;
    t = t_new;
    if (settled) break;
  }
  return (p0 + s * u - (q0 + t * v)).norm();
}

PairLayout fully_latched_layout(const ShapeSpec& shape, double gap_fraction) {
  constexpr double kPi = 3.14159265358979323846;
  const double crown = shape.values.number("crown"), legs = shape.values.number("legs");
  const double theta_deg = shape.values.number("theta");
  const double d = shape.sphere_diameter, g = gap_fraction * d, th = theta_deg * kPi / 180;
  if (legs * std::sin(th) <= d + g)
    throw InputError("shape '" + shape.name + "': legs w sin(theta) = " + number_text(legs * std::sin(th)) +
                     " m cannot reach under another staple's crown (needs more than d + g = " + number_text(d + g) +
                     " m)");
  PairLayout layout;
  layout.y_B = d + g;
  layout.z_B = -(d + g);
  layout.rotation_A_deg = Vec3::Zero();
  layout.rotation_B_deg = Vec3(-90, 0, 0);
  layout.rotation_C_deg = Vec3::Zero();

  const std::vector<Vec3> backbone = backbone_polyline(shape);  // tip, left elbow, right elbow, tip
  const Vec3 a_elbow = backbone[2], a_tip = backbone[3];         // A's right leg (A at x = 0)
  const Eigen::AngleAxisd to_B(-kPi / 2, Vec3::UnitX());
  auto b_left_leg = [&](double x_B, Vec3& elbow, Vec3& tip) {
    const Vec3 offset(x_B, layout.y_B, layout.z_B);
    elbow = offset + to_B * backbone[1];
    tip = offset + to_B * backbone[0];
  };
  auto distance = [&](double x_B) {
    Vec3 e, t;
    b_left_leg(x_B, e, t);
    return segment_distance(a_elbow, a_tip, e, t);
  };
  // Start with B's left leg crossing the plane y = 0 under A's crown centre: far from A's
  // right leg. The distance is convex in x_B, so it decreases monotonically until the legs cross.
  double lo = 0.5 * crown - (d + g) / std::tan(th);
  const double target = d + g;
  if (!(distance(lo) > target))
    throw InputError("shape '" + shape.name + "': at theta = " + number_text(theta_deg) +
                     " deg the U is too closed for another staple's leg to pass through it (the legs would "
                     "overlap in the latched layout)");
  const double step = 0.01 * crown, start = lo;
  double hi = lo;
  while (distance(hi) > target) {
    lo = hi;
    hi += step;
    if (hi > start + 2 * (crown + legs))
      throw InputError("shape '" + shape.name + "': the legs of two latched staples never come within d + g of each "
                       "other (no fully latched layout)");
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (distance(mid) > target ? lo : hi) = mid;
  }
  layout.x_A = 0;
  layout.x_B = lo;
  layout.x_C = 2 * lo;
  layout.leg_distance = distance(lo);
  return layout;
}

}  // namespace tangle
