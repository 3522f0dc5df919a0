// An arbitrary polyline given by its vertices in the particle frame.
#include "src/scene/shapes.hpp"

namespace tangle {

ShapeKind polyline_kind() {
  using namespace schema;
  ShapeKind k;
  k.name = "polyline";
  k.keys = {of_type(Type::Vec3List, "shapes", "points", "", "m",
                    "Vertices of the polyline in the particle frame, [[x, y, z], ...]; at least 2, no zero-length "
                    "segment.")};
  k.backbone = [](const ValueTable& v) { return v.points("points"); };
  k.reference_length = [](const ValueTable& v) {
    const std::vector<Vec3>& p = v.points("points");
    double length = 0;
    for (std::size_t i = 1; i < p.size(); ++i) length += (p[i] - p[i - 1]).norm();
    return length;
  };
  k.check = [](const ValueTable& v) {
    std::vector<ShapeProblem> problems;
    const std::vector<Vec3>& p = v.points("points");
    if (p.size() < 2) problems.push_back({"points", "a polyline needs at least 2 points"});
    for (std::size_t i = 1; i < p.size(); ++i)
      if ((p[i] - p[i - 1]).norm() == 0)
        problems.push_back({"points[" + std::to_string(i) + "]", "zero-length segment (point " + std::to_string(i) +
                                                                    " equals point " + std::to_string(i - 1) + ")"});
    return problems;
  };
  return k;
}

}  // namespace tangle
