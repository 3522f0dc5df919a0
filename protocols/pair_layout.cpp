#include "protocols/pair_layout.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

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

namespace {
constexpr double kPi = 3.14159265358979323846;

/// A staple of the layout: its crown centre and its turn about the pull axis x.
struct Placed {
  Vec3 centre;
  double turn_deg = 0;
  Eigen::AngleAxisd rotation() const { return Eigen::AngleAxisd(turn_deg / 180 * kPi, Vec3::UnitX()); }
  Vec3 operator()(const Vec3& v) const { return centre + rotation() * v; }
  std::vector<Vec3> of(const std::vector<Vec3>& backbone) const {
    std::vector<Vec3> out;
    for (const Vec3& v : backbone) out.push_back((*this)(v));
    return out;
  }
};

/// Angle [deg] about x of the plane holding the crown axis and the leg from `elbow` to `tip`,
/// measured from the plane of a leg pointing to -z.
double leg_plane_deg(const Vec3& elbow, const Vec3& tip) {
  const Vec3 v = tip - elbow;
  return std::atan2(v.y(), -v.z()) * 180 / kPi;
}

/// Direction (0, sin a, -cos a) of a leg in the plane at angle a [deg]; exact at quarter
/// turns, so that right-angle layouts place the staples exactly.
Vec3 leg_direction(double deg) {
  const double quarters = deg / 90;
  if (quarters == std::round(quarters)) {
    const int q = ((static_cast<int>(quarters) % 4) + 4) % 4;
    const double sin_table[4] = {0, 1, 0, -1}, cos_table[4] = {1, 0, -1, 0};
    return Vec3(0, sin_table[q], -cos_table[q]);
  }
  const double a = deg / 180 * kPi;
  return Vec3(0, std::sin(a), -std::cos(a));
}

/// Whether the backbone, read from its other end, equals its image under `map` (to 1e-12
/// of its size): the symmetry that exchanges the two ends of the shape.
bool ends_exchanged_by(const std::vector<Vec3>& p, const Eigen::Matrix3d& map) {
  double size = 0;
  for (const Vec3& v : p) size = std::max(size, v.norm());
  for (std::size_t k = 0; k < p.size(); ++k)
    if ((p[p.size() - 1 - k] - map * p[k]).norm() > 1e-12 * size) return false;
  return true;
}

/// Closest centre-line distance between two placed backbones.
double backbone_distance(const std::vector<Vec3>& p, const std::vector<Vec3>& q) {
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    for (std::size_t j = 0; j + 1 < q.size(); ++j)
      closest = std::min(closest, segment_distance(p[i], p[i + 1], q[j], q[j + 1]));
  return closest;
}

/// The largest x offset of B for which `distance` (decreasing in x until the legs cross)
/// stays above `target`, searched from `start` in steps of `step` and refined by bisection.
double latched_offset(const ShapeSpec& shape, const std::function<double(double)>& distance, double start,
                      double step, double limit, double target) {
  double lo = start, hi = start;
  while (distance(hi) > target) {
    lo = hi;
    hi += step;
    if (hi > start + limit)
      throw InputError("shape '" + shape.name + "': the legs of two latched staples never come within d + g of each "
                       "other (no fully latched layout)");
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (distance(mid) > target ? lo : hi) = mid;
  }
  return lo;
}

/// C as A's image under the symmetry of B that exchanges its ends (see the header).
Placed image_of_A(const ShapeSpec& shape, const std::vector<Vec3>& backbone, const Placed& B) {
  const Eigen::Matrix3d mirror_x = Vec3(-1, 1, 1).asDiagonal(), half_turn_z = Vec3(-1, -1, 1).asDiagonal();
  if (ends_exchanged_by(backbone, mirror_x)) return {Vec3(2 * B.centre.x(), 0, 0), 0};
  if (ends_exchanged_by(backbone, half_turn_z)) {
    const Vec3 axis = B.rotation() * Vec3::UnitZ(), r = -B.centre;
    return {B.centre + 2 * r.dot(axis) * axis - r, 2 * B.turn_deg};
  }
  throw InputError("shape '" + shape.name + "': the pair test needs a shape whose two ends are exchanged by a "
                   "mirror through its mid-plane or by a half-turn about its z axis");
}
}  // namespace

PairLayout fully_latched_layout(const ShapeSpec& shape, double gap_fraction) {
  const double crown = shape.values.number("crown"), legs = shape.values.number("legs");
  const double theta_deg = shape.values.number("theta");
  const double d = shape.sphere_diameter, g = gap_fraction * d, th = theta_deg * kPi / 180;
  const double target = d + g;
  if (legs * std::sin(th) <= target)
    throw InputError("shape '" + shape.name + "': legs w sin(theta) = " + number_text(legs * std::sin(th)) +
                     " m cannot reach under another staple's crown (needs more than d + g = " + number_text(target) +
                     " m)");
  const std::vector<Vec3> backbone = backbone_polyline(shape);  // tip, left elbow, right elbow, tip
  const double phi_left = leg_plane_deg(backbone[1], backbone[0]), phi_right = leg_plane_deg(backbone[2], backbone[3]);
  const double phi_B = phi_right - phi_left - 90;
  const Vec3 offset = target * (leg_direction(phi_right) - leg_direction(phi_B + phi_left));

  auto B_at = [&](double x_B) { return Placed{Vec3(x_B, offset.y(), offset.z()), phi_B}; };
  auto distance = [&](double x_B) {
    const Placed B = B_at(x_B);
    return segment_distance(backbone[2], backbone[3], B(backbone[1]), B(backbone[0]));
  };
  // Start with B's left leg crossing A's crown axis under A's crown centre: far from A's
  // right leg. The distance is convex in x_B, so it decreases monotonically until the legs cross.
  const double start = 0.5 * crown - target / std::tan(th);
  if (!(distance(start) > target))
    throw InputError("shape '" + shape.name + "': at theta = " + number_text(theta_deg) +
                     " deg the U is too closed for another staple's leg to pass through it (the legs would "
                     "overlap in the latched layout)");
  const double x_B = latched_offset(shape, distance, start, 0.01 * crown, 2 * (crown + legs), target);

  const Placed placed[3] = {{Vec3::Zero(), 0}, B_at(x_B), image_of_A(shape, backbone, B_at(x_B))};
  PairLayout layout;
  for (int k = 0; k < 3; ++k) {
    layout.centre[k] = placed[k].centre;
    layout.rotation_deg[k] = Vec3(placed[k].turn_deg, 0, 0);
  }
  layout.leg_distance = distance(x_B);
  // The search only keeps the two facing legs apart; a shape whose other parts reach the
  // neighbour (a leg under the crown, a long elbow) would start the test overlapped.
  const double clearance = neighbour_clearance(shape, layout);
  if (clearance < target * (1 - 1e-9))
    throw InputError("shape '" + shape.name + "': in the latched layout two staples come within " +
                     number_text(clearance) + " m of each other, closer than d + g = " + number_text(target) +
                     " m (this shape cannot be latched leg-through-U as the pair test places it)");
  return layout;
}

double neighbour_clearance(const ShapeSpec& shape, const PairLayout& layout) {
  const std::vector<Vec3> backbone = backbone_polyline(shape);
  std::vector<Vec3> placed[3];
  for (int k = 0; k < 3; ++k) {
    TANGLE_CHECK(layout.rotation_deg[k].tail<2>().isZero(), "pair layout turns staples about x only");
    placed[k] = Placed{layout.centre[k], layout.rotation_deg[k].x()}.of(backbone);
  }
  return std::min(backbone_distance(placed[0], placed[1]), backbone_distance(placed[1], placed[2]));
}

}  // namespace tangle
