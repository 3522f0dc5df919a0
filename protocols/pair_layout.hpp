#pragma once
// Geometry of the pair-strength test (docs/design.md §4.1): three staples latched like chain
// links, leg-through-U at their facing ends, crowns along the pull axis x.
#include <array>

#include "src/scene/scene.hpp"

namespace tangle {

struct PairLayout {
  std::array<Vec3, 3> centre;        ///< crown centres of A, B, C [m]
  std::array<Vec3, 3> rotation_deg;  ///< rotation vectors of A, B, C [deg]
  double leg_distance = 0;           ///< closest approach of A's right leg and B's left leg [m]
};

/// Fully latched layout for the staple-like (hooked) `shape` with gap g = gap_fraction * d.
/// A sits at the origin unrotated. B is turned about x so that its left leg's plane is
/// perpendicular to A's right leg's plane, and offset across both planes by d + g; its x is
/// the largest offset for which those two legs keep a centre-line distance of at least d + g.
/// C is A's image under a symmetry of B: the mirror through B's mid-plane for a shape that
/// is mirror-symmetric in x, else the half-turn about B's own z axis (a chiral shape such as
/// a twisted staple keeps its handedness). Throws InputError when the U is too shallow or too
/// closed to hold a leg, when any two neighbours would come closer than d + g, or when the
/// shape has neither symmetry.
PairLayout fully_latched_layout(const ShapeSpec& shape, double gap_fraction);

/// Closest centre-line distance between neighbouring staples (A and B, B and C) of the layout.
double neighbour_clearance(const ShapeSpec& shape, const PairLayout& layout);

/// Closest distance between segments [p0,p1] and [q0,q1].
double segment_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);

}  // namespace tangle
