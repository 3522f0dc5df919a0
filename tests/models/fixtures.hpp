#pragma once
// Hand-built systems for the model tests: bonded chains of spheres with correct reference
// data (src/build/bond_reference.hpp make_bond), their exclusions, and scenes with only what a test needs.
#include <cmath>
#include <string>
#include <vector>

#include "models/bond.hpp"
#include "src/core/neighbours.hpp"
#include "src/core/state.hpp"
#include "models/model_spec.hpp"

namespace tangle::test {

/// Steel-like beam rigidities of a circular wire of diameter D.
inline BeamStiffness circular_section(double D, double E = 200e9, double nu = 0.3) {
  SectionSpec section;
  section.kind = SectionSpec::Kind::Circle;
  section.diameter = D;
  MaterialSpec material{"steel", E, nu, 7850};
  return beam_stiffness(section, material);
}

/// Rectangular wire of width b along e1 and thickness h along e2 (I about e1 = b h^3/12).
inline BeamStiffness rectangular_section(double b, double h, double E = 200e9, double nu = 0.3) {
  SectionSpec section;
  section.width = b;
  section.thickness = h;
  MaterialSpec material{"steel", E, nu, 7850};
  return beam_stiffness(section, material);
}

/// Append a particle: spheres at `points` (orientations `q`, or all identity), radius r,
/// bonds between consecutive spheres with section axis e1 = `e1_world` (made normal to each
/// bond), exclusions for pairs that overlap or touch in this stress-free shape. With
/// finalize = false the caller calls sys.exclusions.finalize() after the last particle.
inline void add_chain(System& sys, const std::string& name, const std::vector<Vec3>& points, double r,
                      const BeamStiffness& stiff, const Vec3& e1_world = Vec3::UnitZ(),
                      std::vector<Quat> q = {}, double mass = 1e-6, bool finalize = true) {
  if (q.empty()) q.assign(points.size(), Quat::Identity());
  Particle p;
  p.name = name;
  p.shape = "chain";
  p.first_sphere = static_cast<int>(sys.spheres.size());
  p.sphere_count = static_cast<int>(points.size());
  p.first_bond = static_cast<int>(sys.bonds.size());
  const int pi = static_cast<int>(sys.particles.size());
  Spheres& s = sys.spheres;
  for (std::size_t k = 0; k < points.size(); ++k) {
    s.x.push_back(points[k]);
    s.q.push_back(q[k]);
    s.v.push_back(Vec3::Zero());
    s.omega.push_back(Vec3::Zero());
    s.radius.push_back(r);
    s.mass.push_back(mass);
    s.inertia.push_back(0.4 * mass * r * r);
    s.particle.push_back(pi);
  }
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const int i = p.first_sphere + static_cast<int>(k);
    Vec3 e1 = e1_world;
    const Vec3 t = (points[k + 1] - points[k]).normalized();
    if ((e1 - t * t.dot(e1)).norm() < 1e-6) e1 = t.unitOrthogonal();
    sys.bonds.push_back(make_bond(i, i + 1, points[k], q[k], points[k + 1], q[k + 1], e1, stiff));
  }
  p.bond_count = static_cast<int>(sys.bonds.size()) - p.first_bond;
  for (int a = 0; a < p.sphere_count; ++a)
    for (int b = a + 1; b < p.sphere_count; ++b)
      if ((points[a] - points[b]).norm() <= 2 * r * (1 + 1e-12)) sys.exclusions.add(p.first_sphere + a, p.first_sphere + b);
  if (finalize) sys.exclusions.finalize();
  sys.particles.push_back(p);
}

/// Straight chain from `start` along unit `dir`: `count` spheres at spacing s.
inline std::vector<Vec3> straight(const Vec3& start, const Vec3& dir, int count, double s) {
  std::vector<Vec3> p;
  for (int k = 0; k < count; ++k) p.push_back(start + k * s * dir);
  return p;
}

/// The default model with friction mu, no gravity, walls or rods.
inline ModelSpec bare_scene(double mu = 0.3) {
  ModelSpec sc;
  sc.friction = mu;
  return sc;
}

}  // namespace tangle::test
