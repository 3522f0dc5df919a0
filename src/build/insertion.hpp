#pragma once
// Random sequential insertion of particles of one shape into a box, and the packing fraction
// of a pile. Each particle is drawn with an orientation uniform on SO(3) and a position uniform
// over those that keep all its spheres inside the region, and is kept only when none of its
// spheres comes closer than the gap to a sphere of an earlier particle. The caller chooses the
// region, which gives both ways of making a pile with the one function: the container itself
// (fill the pile's volume directly) or a taller column above it (the particles are then rained
// in under gravity).
#include <cstdint>
#include <vector>

#include "src/core/state.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

/// An axis-aligned box [m].
struct Box {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
};

struct InsertionOptions {
  Box region;                          ///< where the particles go [m]
  int count = 0;                       ///< particles to place
  std::uint64_t seed = 1;              ///< seed of the random stream (std::mt19937_64)
  double gap = 0;                      ///< least surface gap between spheres of different particles [m]
  double wall_gap = 0;                 ///< least gap between a sphere's surface and the region's faces [m]
  int attempts_per_particle = 100000;  ///< draws for one particle before the region counts as full
};

/// Placements of options.count particles of `shape` (named "SHAPE_K", keys left to the caller)
/// by random sequential insertion into options.region. Sphere centres of different particles
/// end at least d + gap apart, and every sphere lies inside the region by its radius plus the
/// wall gap. The sphere positions tested are the builder's for these placements. The draws
/// come from the raw output of std::mt19937_64, without the standard distributions (whose
/// output depends on the library), so a seed gives the same draws on every platform; the
/// placements then agree to the rounding of the trigonometric functions. A cell grid over the
/// placed spheres makes each draw cost one particle's spheres, and the insertion O(count) at a
/// fixed density. Throws InputError for a bad option, and when a particle finds no place within
/// attempts_per_particle draws: how many were placed, in which region, and what to change.
std::vector<PlacementSpec> insert_particles(const ShapeSpec& shape, const InsertionOptions& options);

/// Height of a pile above the container's floor (z = container.min.z, gravity along -z) [m]:
/// the smallest height at or below which the tops (z + r) of at least `fraction` of the
/// spheres lie, so that a few spheres above the pile do not raise it. Throws InputError for a
/// fraction outside (0, 1].
double pile_height(const Spheres& spheres, const Box& container, double fraction = 0.95);

/// Wire volume of the built particles [m^3]: for each, its shape's section area times its
/// backbone length, the sum of its bonds' rest lengths (every backbone vertex carries a
/// sphere, so this is the polyline's length); the same as the particles' mass over density.
double wire_volume(const System& system, const SceneSpec& scene);

/// Packing fraction of the pile in the container [-]: the wire volume over the container's
/// footprint (x, y) area times the pile height at `fraction` (pile_height()).
double packing_fraction(const System& system, const SceneSpec& scene, const Box& container,
                        double fraction = 0.95);

}  // namespace tangle
