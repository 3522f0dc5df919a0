#pragma once
// Particle builder: turns the scene's shapes and placements into spheres, bonds and the
// same-particle contact exclusions (DESIGN 2, 3.1, 3.2).
#include <map>
#include <string>
#include <vector>

#include "src/core/state.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

/// Backbone polyline of a shape, in the particle frame [m]. Staple: tip, left elbow,
/// right elbow, tip, with the crown from (-l/2,0,0) to (l/2,0,0) and legs along
/// (cos theta, 0, -sin theta) and (-cos theta, 0, -sin theta).
std::vector<Vec3> backbone_polyline(const ShapeSpec& shape);

/// The built scene: the mechanical system plus the sphere indices of each named group.
struct BuiltScene {
  System system;
  std::map<std::string, std::vector<int>> groups;
};

/// Builds every particle of the scene. Throws InputError (naming the group, file and line)
/// for a group that selects no sphere, or a placement whose shape cannot be discretised.
BuiltScene build_scene(const SceneSpec& scene);

}  // namespace tangle
