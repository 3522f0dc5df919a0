#pragma once
// Stress-free reference data of a beam bond (docs/design.md §3.1), shared by the particle builder and
// by hand-built systems in tests and benchmarks.
#include <limits>

#include "src/core/state.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

/// Section rigidities of a beam segment [N, N m^2] and its yield moment M_y [N m]; a bond of
/// length r0 gets k_r = EA/r0, k_s = GA/r0, k_b1 = EI1/r0, k_b2 = EI2/r0, k_t = GJ/r0.
struct BeamStiffness {
  double EA = 0, GA = 0, EI1 = 0, EI2 = 0, GJ = 0;
  double yield_moment = std::numeric_limits<double>::infinity();
};

/// Rigidities of a wire section in a material; yield_stress > 0 adds a plastic hinge with
/// M_y = sigma_y Z (Z the plastic modulus about e1), 0 leaves bending elastic.
BeamStiffness beam_stiffness(const SectionSpec& section, const MaterialSpec& material, double yield_stress = 0);

/// Reference data of a bond built from the stress-free poses (X_i, q_i0), (X_j, q_j0) and the
/// world direction of section axis e1 (made orthogonal to the bond axis): b_i, b_j, Q0, e1, e2, t
/// as in docs/design.md §3.1, stiffnesses = section rigidities / r0.
Bond make_bond(int i, int j, const Vec3& Xi, const Quat& qi0, const Vec3& Xj, const Quat& qj0,
               const Vec3& e1_world, const BeamStiffness& stiffness);

}  // namespace tangle
