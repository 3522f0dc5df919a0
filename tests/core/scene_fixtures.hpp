#pragma once
// Programmatic scenes for core tests (no TOML involved).
#include <random>
#include <string>

#include "src/scene/scene.hpp"

namespace tangle::test {

/// A steel staple shape with the paper's dimensions and crown-leg angle theta [deg].
inline ShapeSpec paper_staple(double theta_deg, double spacing = 0.45e-3) {
  ShapeSpec shape;
  shape.name = "staple";
  shape.kind = "staple";
  shape.values.set("crown", 12.27e-3);
  shape.values.set("legs", 5.78e-3);
  shape.values.set("theta", theta_deg);
  shape.sphere_diameter = 0.45e-3;
  shape.spacing = spacing;
  shape.section.width = 0.48e-3;
  shape.section.thickness = 0.43e-3;
  shape.material = "steel";
  return shape;
}

inline SceneSpec scene_with_shape(const ShapeSpec& shape) {
  SceneSpec scene;
  scene.source = "<test>";
  scene.materials["steel"] = MaterialSpec{"steel", 200e9, 0.3, 7850};
  scene.shapes[shape.name] = shape;
  return scene;
}

/// n staples at random positions in a cube of side `box` [m] with random orientations.
inline SceneSpec random_staples(int n, double box, double theta_deg, unsigned seed) {
  SceneSpec scene = scene_with_shape(paper_staple(theta_deg));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    PlacementSpec p;
    p.name = "p" + std::to_string(k);
    p.shape = "staple";
    p.position = Vec3(u(rng), u(rng), u(rng)) * box;
    p.rotation_deg = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized() * (360 * u(rng));
    scene.particles.push_back(p);
  }
  return scene;
}

}  // namespace tangle::test
