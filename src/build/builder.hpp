#pragma once
// Particle builder: turns the scene's shapes and placements into spheres, bonds and the
// same-particle contact exclusions (docs/design.md §2, §3.1, §3.2).
#include <map>
#include <string>
#include <vector>

#include "src/core/state.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

/// Backbone polyline of a shape, in the particle frame [m] (its kind's, src/scene/shapes.hpp).
std::vector<Vec3> backbone_polyline(const ShapeSpec& shape);

/// Sphere centres of a shape in the particle frame [m], as the builder places them: one on
/// every backbone vertex and evenly along each segment at spacing <= s (docs/design.md §2).
std::vector<Vec3> sphere_centres(const ShapeSpec& shape);

/// Orientation of a placement from its rotation vector [deg], as the builder applies it.
Quat placement_rotation(const Vec3& rotation_deg);

/// The built scene: the mechanical system plus the sphere indices of each named group.
struct BuiltScene {
  System system;
  std::map<std::string, std::vector<int>> groups;
};

/// Builds every particle of the scene. Throws InputError naming the key (file and line) of a
/// group that selects no sphere or a placement whose shape cannot be discretised.
BuiltScene build_scene(const SceneSpec& scene);

}  // namespace tangle
