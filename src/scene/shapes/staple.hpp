#pragma once
// The staple (docs/design.md §2): crown l along x from (-l/2, 0, 0) to (l/2, 0, 0), legs of
// length w at the crown-leg angle theta, the left one along (cos theta, 0, -sin theta), the
// right one along (-cos theta, 0, -sin theta); backbone tip, left elbow, right elbow, tip.
#include "src/scene/shapes.hpp"

namespace tangle {

ShapeKind staple_kind();
/// The staple's keys (crown, legs, theta), shared by the kinds derived from it.
std::vector<schema::Key> staple_keys();
/// Tip, left elbow, right elbow, tip of a staple of crown l, legs w and angle theta [deg].
std::vector<Vec3> staple_backbone(double l, double w, double theta_deg);

}  // namespace tangle
