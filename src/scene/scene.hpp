#pragma once
// A validated scene: what the TOML file asked for, in SI units, defaults filled in.
// Produced by load_scene() (src/scene/scene_loader.hpp), consumed by the builder and the run.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "src/core/types.hpp"

namespace tangle {

struct MaterialSpec {
  std::string name;
  double young_modulus = 200e9;  ///< E [Pa]
  double poisson_ratio = 0.3;    ///< nu [-]
  double density = 7850;         ///< rho [kg/m^3]
  double shear_modulus() const { return young_modulus / (2 * (1 + poisson_ratio)); }
};

/// Wire cross-section. Rectangle: width along the section axis e1 (the shape's plane normal),
/// thickness along e2 (in the shape's plane). Circle: diameter.
struct SectionSpec {
  enum class Kind { Rectangle, Circle } kind = Kind::Rectangle;
  double width = 0.48e-3;      ///< [m]
  double thickness = 0.43e-3;  ///< [m]
  double diameter = 0.45e-3;   ///< [m] (circle only)
  double area() const;         ///< A [m^2]
  double inertia_e1() const;   ///< I about e1 [m^4] (bending in the shape's plane)
  double inertia_e2() const;   ///< I about e2 [m^4] (bending out of the plane)
  double torsion_constant() const;  ///< J [m^4] (Saint-Venant for the rectangle)
  /// Plastic section modulus Z about e1 [m^3]: width*thickness^2/4 (rectangle), d^3/6 (circle).
  double plastic_modulus() const {
    return kind == Kind::Rectangle ? width * thickness * thickness / 4 : diameter * diameter * diameter / 6;
  }
};

struct ShapeSpec {
  std::string name;
  enum class Kind { Staple, Rod, Polyline } kind = Kind::Staple;
  // staple
  double crown = 12.27e-3;   ///< crown length l [m]
  double legs = 5.78e-3;     ///< leg length w [m]
  double theta_deg = 90;     ///< crown-leg angle theta [deg]
  // rod
  double length = 10e-3;     ///< [m]
  // polyline: vertices in the particle frame [m]
  std::vector<Vec3> points;
  // discretisation and section (all kinds)
  double sphere_diameter = 0.45e-3;  ///< d [m]
  double spacing = 0.45e-3;          ///< maximum sphere spacing s along the backbone [m]
  SectionSpec section;
  std::string material;              ///< name of a MaterialSpec
  double yield_stress = 0;           ///< sigma_y [Pa]; 0 = elastic bending (no plastic hinge)
};

struct PlacementSpec {
  std::string name;
  std::string shape;
  Vec3 position = Vec3::Zero();          ///< particle-frame origin in the world [m]
  Vec3 rotation_deg = Vec3::Zero();      ///< rotation vector (axis * angle) [deg]
  std::size_t source_line = 0;           ///< line of the [[particles]] entry, for messages
};

/// A named set of spheres and the boundary condition applied to it.
struct GroupSpec {
  std::string name;
  std::vector<std::string> particles;    ///< particle names; empty = all particles
  std::optional<Vec3> box_min, box_max;  ///< optional world box at build time [m]
  enum class Motion { Clamp, Velocity } motion = Motion::Clamp;
  Vec3 velocity = Vec3::Zero();          ///< prescribed velocity of a moving group [m/s]
  double ramp_time = 0;                  ///< smooth start: the velocity is reached after this [s]
  std::size_t source_line = 0;
};

struct ContactSpec {
  enum class Law { Hertz, Hooke } law = Law::Hertz;
  double normal_stiffness = 1e5;   ///< K_n [N/m]
  double tangential_ratio = 2.0 / 7.0;  ///< k_t / K_n [-]
  double friction = 0.3;           ///< mu [-]
  double restitution = 0.5;        ///< e [-] (explicit path only)
  bool self_contact = true;
};

struct WallSpec {
  std::string name;
  Vec3 point = Vec3::Zero();       ///< a point of the plane [m]
  Vec3 normal = Vec3::UnitZ();     ///< unit normal into the free side
};

struct RodSpec {
  std::string name;
  double x = 0, y = 0;             ///< axis position [m] (vertical axis)
  double radius = 0.5e-3;          ///< [m]
};

struct OutputSpec {
  std::string directory = "out";
  bool vtk = true;
  bool plots = true;
  int snapshots = 20;              ///< VTK snapshots over the run (first and last included)
};

/// The pair-strength protocol (DESIGN 4.1): places staples A, B, C of `shape` fully latched,
/// clamps the far leg and far half crown of A and C, and pulls them apart along x.
struct PairTestSpec {
  std::string shape;
  double gap_fraction = 0.01;      ///< g / d [-]
  double pull_speed = 0.05;        ///< speed of each clamp [m/s] (explicit path)
  double max_extension = 1.0;      ///< stop at u / l = this at the latest [-]
  double release_extension = 0.02; ///< B is released after this u / l without contact past the peak [-]
  double ramp_extension = 0.01;    ///< the pull speed is reached smoothly over this u / l [-]
  double sample_extension = 1e-3;  ///< u / l between rows of the force series [-]
};

struct SolverSpec {
  enum class Kind { Explicit, Quasistatic } kind = Kind::Explicit;
  // quasi-static path (increments are fractions of the staple crown l)
  enum class Nonlinear { Newton, Kinsol } nonlinear = Nonlinear::Newton;
  double increment = 1e-3;         ///< first increment of u / l [-]
  double min_increment = 1e-6;     ///< floor of u / l increments [-]
  double max_increment = 2e-3;     ///< ceiling of u / l increments [-]
  double tolerance = 1e-6;         ///< scaled residual tolerance [-]
  int max_iterations = 50;         ///< iterations per solve
  int friction_iterations = 20;    ///< solves of the friction-lag fixed point
  double friction_tolerance = 1e-6;///< settled normal forces, over K_n d [-]
  double friction_smoothing = 0.01;///< band of the friction potential at the cap, over xi_c [-]
  bool predictor = true;           ///< secant predictor of the quasi-static increments
  bool cross_check = false;        ///< the other nonlinear solver re-solves each increment
  double max_slip = 0.1;           ///< largest contact slide per quasi-static increment, over d [-]
  // both paths
  double time_step = 0;            ///< [s]; 0 = safety * stable estimate
  double safety = 0.5;             ///< fraction of the stable time step [-]
  double mass_scale = 1;           ///< density scaling factor [-]
  double local_damping = 0;        ///< Cundall coefficient [-]
  double skin = 0;                 ///< neighbour skin [m]; 0 = d/4
  double duration = 0;             ///< simulated time of a scene without a protocol [s]
  double max_overlap = 0.5;        ///< a run stops when a contact overlap exceeds this fraction of d [-]
};

struct SceneSpec {
  std::string source;              ///< file name, or "<default>" for the embedded scene
  std::string name = "scene";
  std::map<std::string, MaterialSpec> materials;
  std::map<std::string, ShapeSpec> shapes;
  std::vector<PlacementSpec> particles;
  std::vector<GroupSpec> groups;
  ContactSpec contact;
  std::optional<Vec3> gravity;     ///< [m/s^2]; absent = no gravity term
  std::vector<WallSpec> walls;
  std::vector<RodSpec> rods;
  OutputSpec output;
  std::optional<PairTestSpec> pair_test;
  SolverSpec solver;
  std::string resolved_toml;       ///< the scene with every default filled in, as TOML text
};

}  // namespace tangle
