#pragma once
// The mechanical state: spheres (structure of arrays), the particles they form and the
// beam bonds that join consecutive spheres of a particle. Built by src/build/builder.hpp.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "src/core/types.hpp"

namespace tangle {

/// Per-sphere state, structure of arrays. Orientation q maps body to world frame.
struct Spheres {
  std::vector<Vec3> x;          ///< centre position [m]
  std::vector<Quat> q;          ///< orientation, unit quaternion, body -> world
  std::vector<Vec3> v;          ///< translational velocity [m/s] (explicit path)
  std::vector<Vec3> omega;      ///< angular velocity, world frame [rad/s] (explicit path)
  std::vector<double> radius;   ///< [m]
  std::vector<double> mass;     ///< [kg]
  std::vector<double> inertia;  ///< rotational inertia about any axis through the centre [kg m^2]
  std::vector<int> particle;    ///< index of the owning particle

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
};

/// Beam bond between spheres i and j (consecutive along one backbone) and its stress-free
/// reference (docs/design.md §3.1). Stiffnesses: k_r = EA/r0, k_s = GA/r0, k_b = EI/r0, k_t = GJ/r0.
struct Bond {
  int i = -1, j = -1;
  double r0 = 0;     ///< reference length |X_j - X_i| [m]
  Vec3 b_i;          ///< R_i0^T (X_j - X_i): reference bond vector in i's body frame [m]
  Vec3 b_j;          ///< R_j0^T (X_i - X_j): reference bond vector in j's body frame [m]
  Quat Q0;           ///< reference relative rotation R_i0^T R_j0
  Vec3 e1, e2, t;    ///< section principal axes and bond axis, unit, in i's body frame
  double k_r = 0;    ///< axial stiffness EA/r0 [N/m]
  double k_s = 0;    ///< shear stiffness GA/r0 [N/m]
  double k_b1 = 0;   ///< bending stiffness about e1, E I1 / r0 [N m/rad]
  double k_b2 = 0;   ///< bending stiffness about e2, E I2 / r0 [N m/rad]
  double k_t = 0;    ///< twist stiffness G J / r0 [N m/rad]
  double yield_moment = std::numeric_limits<double>::infinity();  ///< plastic hinge M_y [N m]
};

/// A particle: a contiguous range of spheres and of bonds, built from one shape.
struct Particle {
  std::string name;   ///< placement name from the scene (may be generated)
  std::string shape;  ///< shape name from the scene
  int first_sphere = 0, sphere_count = 0;
  int first_bond = 0, bond_count = 0;
  std::vector<int> vertex_spheres;  ///< sphere on each backbone vertex, as an index within the particle
  Vec3 centre;        ///< placement position at build time [m]
  Quat orientation;   ///< placement orientation at build time
  std::vector<Vec3> backbone;  ///< backbone polyline vertices at build time, world frame [m]
};

/// Same-particle sphere pairs that never contact: those overlapping or touching in the
/// stress-free shape (docs/design.md §3.2). Sorted, unique, i < j.
class ContactExclusions {
 public:
  void add(int i, int j);
  void finalize();  ///< sort and deduplicate; call once after the last add
  bool excluded(int i, int j) const;
  const std::vector<std::uint64_t>& keys() const { return keys_; }
  std::size_t size() const { return keys_.size(); }
  static std::uint64_t key(int i, int j);

 private:
  std::vector<std::uint64_t> keys_;
};

/// Everything the terms of the energy need about the built scene.
struct System {
  Spheres spheres;
  std::vector<Particle> particles;
  std::vector<Bond> bonds;
  ContactExclusions exclusions;

  /// May spheres i and j ever be in contact? Different particles, or (with self_contact) the
  /// same particle where not excluded.
  bool may_contact(int i, int j, bool self_contact = true) const {
    const int pi = spheres.particle[i], pj = spheres.particle[j];
    if (pi != pj) return true;
    return self_contact && !exclusions.excluded(i, j);
  }
};

}  // namespace tangle
