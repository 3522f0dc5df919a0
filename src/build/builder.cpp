#include "src/build/builder.hpp"

#include <cmath>
#include <sstream>

#include "src/build/bond_reference.hpp"
#include "src/core/errors.hpp"
#include "src/core/neighbours.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {
namespace {

/// Unit normal of the bend at vertex k of the polyline (segments k-1 and k), or a zero
/// vector where there is none (an end, or collinear segments).
Vec3 bend_normal(const std::vector<Vec3>& p, std::size_t k) {
  if (k == 0 || k + 1 >= p.size()) return Vec3::Zero();
  const Vec3 n = (p[k] - p[k - 1]).normalized().cross(p[k + 1] - p[k]);
  return n.norm() > 1e-9 * (p[k + 1] - p[k]).norm() ? Vec3(n.normalized()) : Vec3::Zero();
}

/// The section axis e1 of each segment of the polyline (particle frame): the normal of the
/// bend at its start, else at its end, else that of the segment before (straight runs), else
/// a vector perpendicular to the first segment (a straight backbone). For a planar backbone
/// this is the plane's normal on every segment; a twisted one turns its axes with its bends.
std::vector<Vec3> section_axes(const std::vector<Vec3>& p) {
  std::vector<Vec3> axes(p.size() - 1, Vec3::Zero());
  for (std::size_t k = 0; k + 1 < p.size(); ++k) {
    axes[k] = bend_normal(p, k);
    if (axes[k].isZero()) axes[k] = bend_normal(p, k + 1);
    if (axes[k].isZero() && k > 0) axes[k] = axes[k - 1];
  }
  for (std::size_t k = axes.size(); k-- > 1;)  // a straight lead-in takes the axis of the first bend
    if (axes[k - 1].isZero()) axes[k - 1] = axes[k];
  if (axes[0].isZero()) {
    const Vec3 first = (p[1] - p[0]).normalized();
    const Vec3 trial = std::abs(first.y()) < 0.9 ? Vec3::UnitY() : Vec3::UnitZ();
    axes.assign(axes.size(), (trial - trial.dot(first) * first).normalized());
  }
  return axes;
}

/// Spheres on every vertex and evenly along each segment at spacing <= s (particle frame);
/// `vertices` receives the index of the sphere on each vertex.
std::vector<Vec3> discretise(const std::vector<Vec3>& points, double spacing, std::vector<int>& vertices) {
  std::vector<Vec3> centres{points.front()};
  vertices = {0};
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const Vec3 a = points[k], b = points[k + 1];
    const int intervals = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing - 1e-9)));
    for (int m = 1; m <= intervals; ++m) centres.push_back(a + (b - a) * (double(m) / intervals));
    vertices.push_back(static_cast<int>(centres.size()) - 1);
  }
  return centres;
}

const MaterialSpec& material_of(const SceneSpec& scene, const ShapeSpec& shape) {
  const auto it = scene.materials.find(shape.material);
  if (it == scene.materials.end())
    throw scene.error("shapes." + shape.name + ".material", "no material named '" + shape.material + "'");
  return it->second;
}

/// Appends one particle's spheres and bonds to the system.
void build_particle(const SceneSpec& scene, const PlacementSpec& placement, System& system) {
  const auto shape_it = scene.shapes.find(placement.shape);
  if (shape_it == scene.shapes.end())
    throw scene.error(placement.key, "particle '" + placement.name + "' names no shape '" + placement.shape + "'");
  const ShapeSpec& shape = shape_it->second;
  const MaterialSpec& material = material_of(scene, shape);
  const std::vector<Vec3> polyline = backbone_polyline(shape);
  std::vector<int> vertices;
  const std::vector<Vec3> local = discretise(polyline, shape.spacing, vertices);
  const Quat R = placement_rotation(placement.rotation_deg);
  const std::vector<Vec3> axes = section_axes(polyline);

  Particle particle;
  particle.name = placement.name;
  particle.shape = shape.name;
  particle.centre = placement.position;
  particle.orientation = R;
  for (const Vec3& p : polyline) particle.backbone.push_back(placement.position + R * p);

  Spheres& s = system.spheres;
  const int first = static_cast<int>(s.size());
  const int count = static_cast<int>(local.size());
  const int pid = static_cast<int>(system.particles.size());
  s.resize(first + count);
  particle.first_sphere = first;
  particle.sphere_count = count;
  particle.vertex_spheres = vertices;

  const double A = shape.section.area();
  const double radius = 0.5 * shape.sphere_diameter;
  // Each sphere carries the wire mass of half of each adjacent bond.
  std::vector<double> tributary(count, 0.0);
  for (int k = 0; k + 1 < count; ++k) {
    const double len = (local[k + 1] - local[k]).norm();
    tributary[k] += 0.5 * len;
    tributary[k + 1] += 0.5 * len;
  }
  for (int k = 0; k < count; ++k) {
    const int i = first + k;
    s.x[i] = placement.position + R * local[k];
    s.q[i] = R;  // every sphere starts with the particle's frame: R_i0 = R
    s.radius[i] = radius;
    s.mass[i] = material.density * A * tributary[k];
    s.inertia[i] = 0.4 * s.mass[i] * radius * radius;
    s.particle[i] = pid;
  }

  particle.first_bond = static_cast<int>(system.bonds.size());
  const BeamStiffness stiffness = beam_stiffness(shape.section, material, shape.yield_stress);
  std::size_t segment = 0;
  for (int k = 0; k + 1 < count; ++k) {
    while (k >= vertices[segment + 1]) ++segment;
    if (!((local[k + 1] - local[k]).norm() > 0))
      throw scene.error("shapes." + shape.name + ".spacing", "gives a zero-length bond at sphere " + std::to_string(k) +
                                                               " of particle '" + placement.name + "'", "m");
    // Every sphere starts in the particle's frame R, so b_i is the local bond vector and Q0 = 1.
    system.bonds.push_back(make_bond(first + k, first + k + 1, s.x[first + k], R, s.x[first + k + 1], R,
                                     R * axes[segment], stiffness));
  }
  particle.bond_count = count - 1;

  // Same-particle pairs that overlap or touch in the stress-free shape never contact.
  const double touch_tolerance = 1e-9 * shape.sphere_diameter;
  for (const auto& [a, c] : pairs_within(local, 2 * radius + touch_tolerance)) system.exclusions.add(first + a, first + c);

  system.particles.push_back(std::move(particle));
}

std::vector<int> select_group(const SceneSpec& scene, const GroupSpec& group, const System& system) {
  std::vector<int> particle_ids;
  if (group.particles.empty()) {
    for (std::size_t p = 0; p < system.particles.size(); ++p) particle_ids.push_back(static_cast<int>(p));
  } else {
    for (const std::string& name : group.particles) {
      int found = -1;
      for (std::size_t p = 0; p < system.particles.size(); ++p)
        if (system.particles[p].name == name) found = static_cast<int>(p);
      if (found < 0)
        throw scene.error(group.key, "group '" + group.name + "' names no particle '" + name + "'");
      particle_ids.push_back(found);
    }
  }
  std::vector<int> spheres;
  for (int p : particle_ids) {
    const Particle& particle = system.particles[p];
    for (int i = particle.first_sphere; i < particle.first_sphere + particle.sphere_count; ++i) {
      const Vec3& x = system.spheres.x[i];
      if (group.box_min && group.box_max &&
          ((x.array() < group.box_min->array()).any() || (x.array() > group.box_max->array()).any()))
        continue;
      spheres.push_back(i);
    }
  }
  if (spheres.empty()) throw scene.error(group.key, "group '" + group.name + "' selects no sphere");
  return spheres;
}

/// A sphere takes one prescribed motion and its force counts in one group's reaction: refuses a
/// sphere selected by two groups, naming both.
void check_groups_disjoint(const SceneSpec& scene, const BuiltScene& built) {
  std::vector<int> owner(built.system.spheres.size(), -1);
  for (std::size_t g = 0; g < scene.groups.size(); ++g)
    for (int i : built.groups.at(scene.groups[g].name)) {
      if (owner[i] >= 0) {
        const GroupSpec& first = scene.groups[owner[i]];
        const Particle& particle = built.system.particles[built.system.spheres.particle[i]];
        throw scene.error(scene.groups[g].key,
                          "group '" + scene.groups[g].name + "' selects sphere " +
                              std::to_string(i - particle.first_sphere) + " of particle '" + particle.name +
                              "', which group '" + first.name + "' (" + first.key +
                              ") holds already: a sphere belongs to one group at most");
      }
      owner[i] = static_cast<int>(g);
    }
}

}  // namespace

std::vector<Vec3> backbone_polyline(const ShapeSpec& shape) {
  const ShapeKind* kind = find_shape_kind(shape.kind);
  TANGLE_CHECK(kind != nullptr, "shape '" + shape.name + "' of an unknown kind '" + shape.kind + "'");
  return kind->backbone(shape.values);
}

std::vector<Vec3> sphere_centres(const ShapeSpec& shape) {
  std::vector<int> vertices;
  return discretise(backbone_polyline(shape), shape.spacing, vertices);
}

Quat placement_rotation(const Vec3& rotation_deg) {
  constexpr double kPi = 3.14159265358979323846;
  const Vec3 r = rotation_deg * kPi / 180.0;
  const double angle = r.norm();
  if (angle == 0.0) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(angle, r / angle));
}

BuiltScene build_scene(const SceneSpec& scene) {
  BuiltScene built;
  for (const PlacementSpec& placement : scene.particles) build_particle(scene, placement, built.system);
  built.system.exclusions.finalize();
  for (const GroupSpec& group : scene.groups) built.groups[group.name] = select_group(scene, group, built.system);
  check_groups_disjoint(scene, built);
  return built;
}

}  // namespace tangle
