// The table of shape kinds.
#include "src/scene/shapes.hpp"

#include <algorithm>

#include "src/core/errors.hpp"
#include "src/scene/shapes/staple.hpp"

namespace tangle {

ShapeKind z_staple_kind();  // shapes/z_staple.cpp
ShapeKind rod_kind();       // shapes/rod.cpp
ShapeKind polyline_kind();  // shapes/polyline.cpp

const std::vector<ShapeKind>& shape_kinds() {
  static const std::vector<ShapeKind> table = {
      staple_kind(),
      z_staple_kind(),
      rod_kind(),
      polyline_kind(),
  };
  return table;
}

const ShapeKind* find_shape_kind(const std::string& name) {
  for (const ShapeKind& k : shape_kinds())
    if (k.name == name) return &k;
  return nullptr;
}

std::vector<schema::Key> shape_kind_keys() {
  std::vector<schema::Key> keys;
  for (const ShapeKind& kind : shape_kinds())
    for (const schema::Key& k : kind.keys) {
      TANGLE_CHECK(k.section == "shapes" && k.when_key.empty(), "shape kind '" + kind.name + "' declares key '" +
                                                                     k.name + "' outside [shapes] or with a condition");
      auto same = std::find_if(keys.begin(), keys.end(), [&](const schema::Key& o) { return o.name == k.name; });
      if (same == keys.end()) {
        keys.push_back(schema::when(k, "kind", {kind.name}));
        continue;
      }
      TANGLE_CHECK(same->type == k.type && same->default_toml == k.default_toml && same->unit == k.unit &&
                       same->doc == k.doc,
                   "shape kinds declare key '" + k.name + "' differently");
      same->when_values.push_back(kind.name);
    }
  return keys;
}

}  // namespace tangle
