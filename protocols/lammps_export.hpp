#pragma once
// A scene as a LAMMPS deck (docs/design.md §10): a data file and an input script of the BPM and
// GRANULAR packages that run the scene as tangle's explicit path would, with the same spheres,
// masses, bonds, contact law, boundaries, prescribed motions and time step, writing the forces
// tangle measures under tangle's column names. What LAMMPS cannot express is refused with the
// key that asks for it; what it expresses only approximately is stated in the deck.
#include <string>
#include <vector>

#include "src/scene/scene.hpp"

namespace tangle {

/// The values of a deck, for its text and for the checks of the mapping.
struct LammpsDeck {
  std::string data;                ///< tangle.data
  std::string input;               ///< in.tangle
  std::string pile;                ///< tangle.pile: the `set` commands of a bundle's pile state
  std::vector<std::string> notes;  ///< approximations, stated at the top of in.tangle
  double time_step = 0;            ///< [s]
  long steps = 0;                  ///< the run's length
  long sample_every = 0;           ///< steps between rows of the written series
};

/// The file names a deck writes its series to, in the folder LAMMPS runs in.
constexpr const char* kLammpsPairSeries = "pair_force.lammps.txt";
constexpr const char* kLammpsDynamicsSeries = "dynamics.lammps.txt";
constexpr const char* kLammpsBundleSeries = "bundle_force.lammps.txt";
/// The file of a bundle deck that puts the spheres where the pile state has them.
constexpr const char* kLammpsPileFile = "tangle.pile";

/// The deck of a loaded scene; a bundle scene's deck pulls the clawed pile saved in
/// `pile_state` (its clawed.state), which no other scene takes. Throws InputError naming the
/// key of a feature LAMMPS cannot express.
LammpsDeck lammps_deck(const SceneSpec& scene, const std::string& pile_state = "");

/// Writes DIR/tangle.data, DIR/in.tangle, DIR/scene.resolved.toml and a bundle's DIR/tangle.pile;
/// returns the deck.
LammpsDeck export_lammps(const SceneSpec& scene, const std::string& dir, const std::string& pile_state = "");

/// A series a deck wrote (`fix ave/time` text: a "# step NAME ..." header line, then rows).
struct LammpsSeries {
  std::vector<std::string> columns;        ///< without "step"
  std::vector<std::vector<double>> rows;   ///< one value per column
  int column(const std::string& name) const;  ///< -1 when absent
};
/// Reads a series; InputError when the file is missing or not such a series.
LammpsSeries read_lammps_series(const std::string& path);

}  // namespace tangle
