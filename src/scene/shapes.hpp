#pragma once
// Shape kinds (docs/design.md §2): the one table that maps `shapes.*.kind` to a backbone. A
// kind declares its own keys and turns their values into the backbone polyline in the particle
// frame; every kind shares the discretisation into spheres and the wire section. A new kind is
// one file in src/scene/shapes/ and one row of the table in shapes.cpp.
#include <string>
#include <utility>
#include <vector>

#include "src/core/types.hpp"
#include "src/scene/schema.hpp"
#include "src/scene/values.hpp"

namespace tangle {

/// A problem of a shape's values beyond their keys' bounds: the key (relative to the shape's
/// entry, e.g. "points[3]") and what is wrong.
using ShapeProblem = std::pair<std::string, std::string>;

struct ShapeKind {
  std::string name;                     ///< the value of shapes.*.kind
  std::vector<schema::Key> keys;        ///< its own keys (section "shapes"), without a `when`
  /// Backbone polyline in the particle frame [m], from the shape's values.
  std::vector<Vec3> (*backbone)(const ValueTable& values) = nullptr;
  /// The length forces and extensions are normalised by, l (a staple's crown) [m].
  double (*reference_length)(const ValueTable& values) = nullptr;
  /// Problems of the values that their keys' bounds cannot express (null: none possible).
  std::vector<ShapeProblem> (*check)(const ValueTable& values) = nullptr;
  /// The backbone is tip, left elbow, right elbow, tip: a staple that can latch onto another.
  bool hooked = false;
};

/// The table of shape kinds.
const std::vector<ShapeKind>& shape_kinds();
/// The kind of that name, or nullptr.
const ShapeKind* find_shape_kind(const std::string& name);
/// The keys of every kind, each declared once with `when kind = ...` naming the kinds that use
/// it (kinds that share a key declare it identically; an InvariantError otherwise).
std::vector<schema::Key> shape_kind_keys();

}  // namespace tangle
