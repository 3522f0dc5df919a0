#pragma once
// A validated scene: what the TOML file asked for, in SI units, every default filled in
// (docs/design.md §8.3). The loader (scene_loader.hpp) fills the sections this layer owns
// (scene, materials, shapes, particles, groups, output) into typed specs and keeps every
// entry of every section as a ValueTable, from which the model, the solvers and the protocol
// read the sections they own. Errors about a key found after loading name it with its place in
// the file through SceneSpec::error().
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "src/core/errors.hpp"
#include "src/core/types.hpp"
#include "src/scene/values.hpp"

namespace tangle {

struct MaterialSpec {
  std::string name;
  double young_modulus = 0;  ///< E [Pa]
  double poisson_ratio = 0;  ///< nu [-]
  double density = 0;        ///< rho [kg/m^3]
  double shear_modulus() const { return young_modulus / (2 * (1 + poisson_ratio)); }
};

/// Wire cross-section. Rectangle: width along the section axis e1 (the shape's plane normal),
/// thickness along e2 (in the shape's plane). Circle: diameter.
struct SectionSpec {
  enum class Kind { Rectangle, Circle } kind = Kind::Rectangle;
  double width = 0;      ///< [m] (rectangle)
  double thickness = 0;  ///< [m] (rectangle)
  double diameter = 0;   ///< [m] (circle)
  double area() const;         ///< A [m^2]
  double inertia_e1() const;   ///< I about e1 [m^4] (bending in the shape's plane)
  double inertia_e2() const;   ///< I about e2 [m^4] (bending out of the plane)
  double torsion_constant() const;  ///< J [m^4] (Saint-Venant for the rectangle)
  /// Plastic section modulus Z about e1 [m^3]: width*thickness^2/4 (rectangle), d^3/6 (circle).
  double plastic_modulus() const;
};

/// A particle shape: its kind (src/scene/shapes.hpp) with the kind's own values, and the
/// discretisation and section every kind shares.
struct ShapeSpec {
  std::string name;
  std::string kind;               ///< a row of shape_kinds()
  ValueTable values;              ///< the [shapes.NAME] entry (the kind's keys among them)
  double sphere_diameter = 0;     ///< d [m]
  double spacing = 0;             ///< largest sphere spacing s along the backbone [m]
  SectionSpec section;
  std::string material;           ///< name of a MaterialSpec
  double yield_stress = 0;        ///< sigma_y [Pa]; 0 = elastic bending (no plastic hinge)
};

struct PlacementSpec {
  std::string name;
  std::string shape;
  Vec3 position = Vec3::Zero();      ///< particle-frame origin in the world [m]
  Vec3 rotation_deg = Vec3::Zero();  ///< rotation vector (axis * angle) [deg]
  std::string key;                   ///< the scene key that placed it ("particles[3]", "pair_test"), for messages
};

/// A named set of spheres and the boundary condition applied to it.
struct GroupSpec {
  std::string name;
  std::vector<std::string> particles;    ///< particle names; empty = all particles
  std::optional<Vec3> box_min, box_max;  ///< optional world box at build time [m]
  enum class Motion { Clamp, Velocity } motion = Motion::Clamp;
  Vec3 velocity = Vec3::Zero();          ///< prescribed velocity of a moving group [m/s]
  double ramp_time = 0;                  ///< smooth start: the velocity is reached after this [s]
  std::string key;                       ///< the scene key that made it ("groups[1].name", "pair_test"), for messages
};

struct OutputSpec {
  std::string directory;
  bool vtk = true;
  bool plots = true;
  int snapshots = 0;  ///< VTK snapshots over the run (first and last included)
};

/// Where a key of the scene was given: its place in the file (or on the command line) and
/// its value as written.
struct KeyPlace {
  std::uint32_t line = 0, column = 0;
  bool from_set = false;  ///< given by --set
  std::string value;      ///< the value as TOML text
};

/// "SOURCE:LINE:COL: key 'KEY' = VALUE: what [unit]", or "--set: key ..." for a key given by
/// --set: the one form of every message about a scene key.
std::string key_problem_text(const std::string& source, const KeyPlace& place, const std::string& key,
                             const std::string& what, const std::string& unit = "");

/// "no shape named "stapel" (did you mean "staple"?), defined: a, b": a reference to an entry
/// that does not exist, with the closest name and the names there are.
std::string unknown_name_text(const std::string& what, const std::string& name, const std::vector<std::string>& defined);

struct SceneSpec {
  std::string source;  ///< file name, or "<default>" for the embedded scene
  std::string name;
  std::map<std::string, MaterialSpec> materials;
  std::map<std::string, ShapeSpec> shapes;
  std::vector<PlacementSpec> particles;
  std::vector<GroupSpec> groups;
  OutputSpec output;
  /// Every entry of every section present (defaults filled in), by section, in file order.
  std::map<std::string, std::vector<ValueTable>> sections;
  /// Places of the keys, entries ("particles[2]") and sections given in the file or by --set.
  std::map<std::string, KeyPlace> places;
  std::string resolved_toml;  ///< the scene with every default filled in, as TOML text

  /// The entry of a [table] section, or nullptr when the scene has none.
  const ValueTable* table(const std::string& section) const;
  /// The entries of a section (empty when absent).
  const std::vector<ValueTable>& entries(const std::string& section) const;
  /// "FILE:LINE:COL: key 'KEY' = VALUE: what [unit]" (or "--set: key ..."), placed at the key,
  /// else at the closest entry or section around it that has a place. `value` replaces the
  /// value shown (for a key the scene did not write, e.g. a default).
  InputError error(const std::string& key, const std::string& what, const std::string& unit = "",
                   const std::string& value = "") const;
};

/// Several problems found about the keys of a scene, reported together in file order.
class SceneProblems {
 public:
  /// A problem at a place, its message already formed (key_problem_text()).
  void add(const KeyPlace& place, std::string text);
  /// A problem with a key of a loaded scene (the message and place of SceneSpec::error()).
  void add(const SceneSpec& scene, const std::string& key, const std::string& what, const std::string& unit = "",
           const std::string& value = "");
  bool empty() const { return problems_.empty(); }
  /// Throws one InputError listing every problem (at most 25 lines, --set ones first), if any.
  void throw_if_any() const;

 private:
  struct Problem {
    KeyPlace place;
    std::string text;
  };
  std::vector<Problem> problems_;
};

}  // namespace tangle
