#pragma once
// A bundle-sized packing for benchmarks: 2000 paper staples (55 spheres each, ~110 000
// spheres) on a jittered 20 x 10 x 10 grid filling the paper's 100 x 42 x 35 mm box, with
// random orientations, so that neighbouring staples interpenetrate and touch.
#include <random>
#include <sstream>
#include <string>

#include "protocols/scene.hpp"
#include "src/build/builder.hpp"

namespace tangle::bench {

inline SceneSpec staple_packing_scene(double theta_deg = 90) {
  std::ostringstream toml;
  toml.precision(17);
  toml << "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
       << "[shapes.staple]\nkind = \"staple\"\ntheta = " << theta_deg << "\n"
       << "[solver]\nduration = 1e-3\n";
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1, 1);
  const int nx = 20, ny = 10, nz = 10;
  const Vec3 box(100e-3, 42e-3, 35e-3), cell(box.x() / nx, box.y() / ny, box.z() / nz);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const Vec3 position =
            cell.cwiseProduct(Vec3(i + 0.5 + 0.4 * u(rng), j + 0.5 + 0.4 * u(rng), k + 0.5 + 0.4 * u(rng)));
        const Eigen::AngleAxisd aa(Quat::UnitRandom());
        const Vec3 rotation = aa.axis() * aa.angle() * 180 / 3.14159265358979323846;
        toml << "[[particles]]\nshape = \"staple\"\nposition = [" << position.x() << ", " << position.y() << ", "
             << position.z() << "]\nrotation = [" << rotation.x() << ", " << rotation.y() << ", " << rotation.z()
             << "]\n";
      }
  return load_scene_text(toml.str(), "<packing>");
}

}  // namespace tangle::bench
