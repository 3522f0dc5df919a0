#pragma once
// A bundle-sized packing for benchmarks: 2000 paper staples (55 spheres each, ~110 000
// spheres) on a jittered 20 x 10 x 10 grid filling the paper's 100 x 42 x 35 mm box, with
// random orientations, so that neighbouring staples interpenetrate and touch.
#include <random>
#include <string>

#include "src/core/builder.hpp"
#include "src/scene/scene.hpp"

namespace tangle::bench {

inline SceneSpec staple_packing_scene(double theta_deg = 90) {
  SceneSpec scene;
  scene.source = "<packing>";
  MaterialSpec steel;
  steel.name = "steel";
  scene.materials["steel"] = steel;
  ShapeSpec staple;
  staple.name = "staple";
  staple.material = "steel";
  staple.theta_deg = theta_deg;
  scene.shapes["staple"] = staple;
  scene.contact.friction = 0.3;
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1, 1);
  const int nx = 20, ny = 10, nz = 10;
  const Vec3 box(100e-3, 42e-3, 35e-3), cell(box.x() / nx, box.y() / ny, box.z() / nz);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        PlacementSpec p;
        p.name = "s" + std::to_string(scene.particles.size());
        p.shape = "staple";
        p.position = cell.cwiseProduct(Vec3(i + 0.5 + 0.4 * u(rng), j + 0.5 + 0.4 * u(rng), k + 0.5 + 0.4 * u(rng)));
        const Eigen::AngleAxisd aa(Quat::UnitRandom());
        p.rotation_deg = aa.axis() * aa.angle() * 180 / 3.14159265358979323846;
        scene.particles.push_back(p);
      }
  return scene;
}

}  // namespace tangle::bench
