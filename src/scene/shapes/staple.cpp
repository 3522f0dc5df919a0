#include "src/scene/shapes/staple.hpp"

#include <cmath>

namespace tangle {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::vector<schema::Key> staple_keys() {
  using namespace schema;
  return {
      bounded(flt("shapes", "crown", "12.27e-3", "m", "Crown length l of the staple."), open(0),
              closed(kLargestParticleSize)),
      bounded(flt("shapes", "legs", "5.78e-3", "m", "Leg length w of the staple."), open(0),
              closed(kLargestParticleSize)),
      bounded(flt("shapes", "theta", "90.0", "deg", "Crown-leg angle theta (below 90 closes the U, above 90 opens it)."),
              open(0), open(180)),
  };
}

std::vector<Vec3> staple_backbone(double l, double w, double theta_deg) {
  const double th = theta_deg * kPi / 180.0;
  const Vec3 left(-0.5 * l, 0, 0), right(0.5 * l, 0, 0);
  return {left + w * Vec3(std::cos(th), 0, -std::sin(th)), left, right, right + w * Vec3(-std::cos(th), 0, -std::sin(th))};
}

ShapeKind staple_kind() {
  ShapeKind k;
  k.name = "staple";
  k.keys = staple_keys();
  k.backbone = [](const ValueTable& v) { return staple_backbone(v.number("crown"), v.number("legs"), v.number("theta")); };
  k.reference_length = [](const ValueTable& v) { return v.number("crown"); };
  k.hooked = true;
  return k;
}

}  // namespace tangle
