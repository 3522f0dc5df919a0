#pragma once
// What the model of a scene is made of (docs/design.md §3): the contact law and friction, gravity
// and the boundaries. Read from the scene's [contact], [gravity], [[walls]] and [[rods]] (whose
// keys are declared here), or built by a protocol or a test; the defaults are the schema's.
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "src/core/types.hpp"
#include "src/scene/scene.hpp"
#include "src/scene/schema.hpp"

namespace tangle {

struct WallSpec {
  std::string name;
  Vec3 point = Vec3::Zero();    ///< a point of the plane [m]
  Vec3 normal = Vec3::UnitZ();  ///< normal into the free side (normalised by the model)
};

struct RodSpec {
  std::string name;
  double x = 0, y = 0;  ///< axis position [m] (vertical axis)
  double radius = 0;    ///< [m]
  /// z of the centre of the rounded lower end [m]; -infinity: no end below.
  double bottom = -std::numeric_limits<double>::infinity();
};

struct ModelSpec {
  ModelSpec();  ///< the schema's defaults, no gravity, no boundaries
  std::string law;          ///< normal contact law, a row of normal_laws()
  double normal_stiffness;  ///< K_n [N/m]
  double tangential_ratio;  ///< k_t / K_n [-]
  double friction;          ///< mu [-]
  double restitution;       ///< e [-] (explicit path only)
  bool self_contact;        ///< contact between spheres of one particle that do not touch as built
  std::optional<Vec3> gravity;  ///< [m/s^2]; absent = no gravity term
  std::vector<WallSpec> walls;
  std::vector<RodSpec> rods;
  double skin = 0;  ///< neighbour skin [m]; 0 = a quarter of the smallest sphere diameter
};

/// The keys of [contact], [gravity], [[walls]] and [[rods]].
void add_model_keys(schema::Schema& schema);

/// The model the scene asks for. Throws InputError naming the key of a value the model cannot
/// use (a zero wall normal).
ModelSpec model_spec(const SceneSpec& scene);

}  // namespace tangle
