// A straight rod along x, centred on the particle-frame origin.
#include "src/scene/shapes.hpp"

namespace tangle {

ShapeKind rod_kind() {
  using namespace schema;
  ShapeKind k;
  k.name = "rod";
  k.keys = {bounded(flt("shapes", "length", "10e-3", "m",
                        "Length of the straight rod (along x, centred on the particle-frame origin)."),
                    open(0), closed(schema::kLargestParticleSize))};
  k.backbone = [](const ValueTable& v) {
    const double length = v.number("length");
    return std::vector<Vec3>{Vec3(-0.5 * length, 0, 0), Vec3(0.5 * length, 0, 0)};
  };
  k.reference_length = [](const ValueTable& v) { return v.number("length"); };
  return k;
}

}  // namespace tangle
