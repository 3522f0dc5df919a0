#pragma once
// `tangle export-lammps` and `tangle compare-lammps`: a scene written as a LAMMPS deck
// (protocols/lammps_export.hpp), and the series a LAMMPS run of it wrote set beside tangle's.
#include <string>
#include <vector>

namespace tangle {

struct ExportLammpsRequest {
  std::string scene_file;         ///< empty: the embedded default scene
  std::vector<std::string> sets;  ///< --set overrides
  std::string out_dir;
  std::string pile_state;         ///< --from: a bundle's clawed pile
};

/// Writes OUT/tangle.data, OUT/in.tangle and OUT/scene.resolved.toml and prints what the deck
/// holds. Returns 0; InputError for a scene feature LAMMPS cannot express.
int run_export_lammps(const ExportLammpsRequest& request);

struct CompareLammpsRequest {
  std::string run_dir;     ///< a tangle run of the scene
  std::string lammps_dir;  ///< the folder the deck ran in
  std::string out_dir;     ///< empty: LAMMPS_DIR
};

/// The pair test's F(u) (pair_force.csv against pair_force.lammps.txt), the bundle pull's F(strain)
/// (bundle_force.csv against bundle_force.lammps.txt) or, for any other run,
/// the kinetic energy over time (dynamics.csv against dynamics.lammps.txt), the LAMMPS series
/// interpolated at tangle's rows: OUT/compare_lammps.csv and .png, and the two strengths (or
/// largest kinetic energies) with their relative difference. Returns 0; InputError for a
/// missing or foreign series.
int run_compare_lammps(const CompareLammpsRequest& request);

}  // namespace tangle
