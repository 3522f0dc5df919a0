// The Z-shaped staple (Murphy et al., 2016): a staple whose legs are turned about the crown axis
// in opposite senses, each by half the twist angle, so that the right leg is turned by the whole
// twist relative to the left one. Twist 0 is the staple; 180 deg a Z with both legs in one plane,
// pointing to opposite sides. Each leg bends about the normal of its own elbow plane (the
// builder's section axes); the crown takes the left elbow's.
#include <cmath>

#include "src/scene/shapes/staple.hpp"

namespace tangle {
namespace {
constexpr double kPi = 3.14159265358979323846;

/// v turned by angle a [rad] about the x axis.
Vec3 about_x(const Vec3& v, double a) {
  return Vec3(v.x(), std::cos(a) * v.y() - std::sin(a) * v.z(), std::sin(a) * v.y() + std::cos(a) * v.z());
}
}  // namespace

ShapeKind z_staple_kind() {
  using namespace schema;
  ShapeKind k;
  k.name = "z_staple";
  k.keys = staple_keys();
  k.keys.push_back(bounded(flt("shapes", "twist", "90.0", "deg",
                               "Twist of the legs about the crown: the right leg turned by this relative to the left "
                               "(each by half, in opposite senses); 0 is the staple, 180 a Z."),
                           closed(0), closed(180)));
  k.backbone = [](const ValueTable& v) {
    std::vector<Vec3> p = staple_backbone(v.number("crown"), v.number("legs"), v.number("theta"));
    const double half = 0.5 * v.number("twist") * kPi / 180.0;
    p[0] = p[1] + about_x(p[0] - p[1], -half);
    p[3] = p[2] + about_x(p[3] - p[2], half);
    return p;
  };
  k.reference_length = [](const ValueTable& v) { return v.number("crown"); };
  k.hooked = true;
  return k;
}

}  // namespace tangle
