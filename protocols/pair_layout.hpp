#pragma once
// Geometry of the pair-strength test (docs/design.md §4.1): three staples latched like chain
// links, leg-through-U at their facing ends, crowns along the pull axis x.
#include "src/scene/scene.hpp"

namespace tangle {

struct PairLayout {
  double x_A = 0, x_B = 0, x_C = 0;  ///< staple centres along x [m]
  double y_B = 0, z_B = 0;           ///< offset of B's crown [m]
  Vec3 rotation_A_deg, rotation_B_deg, rotation_C_deg;  ///< rotation vectors [deg]
  double leg_distance = 0;           ///< closest approach of A's right leg and B's left leg [m]
};

/// Fully latched layout for the staple-like (hooked) `shape` with gap g = gap_fraction * d: z_B = -(d+g),
/// y_B = d+g, and x_B the largest centre offset for which A's right leg and B's left leg
/// keep a centre-line distance of at least d + g. Throws InputError when the staple's U is
/// too shallow to hold a leg (w sin(theta) <= d + g).
PairLayout fully_latched_layout(const ShapeSpec& shape, double gap_fraction);

/// Closest distance between segments [p0,p1] and [q0,q1].
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);

}  // namespace tangle
