#pragma once
// The keys of the sections the scene layer reads itself: [scene], [materials.NAME],
// [shapes.NAME] (with every shape kind's own keys), [[particles]], [[groups]], [output].
#include "src/scene/schema.hpp"

namespace tangle {

void add_scene_keys(schema::Schema& schema);

}  // namespace tangle
