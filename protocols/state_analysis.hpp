#pragma once
// The saved states of a run read back for analysis (docs/design.md §9): the run's own scene
// (scene.resolved.toml) built into the system and model its run builds (protocols/run.hpp), the
// states its protocol lists (Protocol::states_table), each read into that system and model, and
// the analyses of src/analysis/ applied to one state: the contacts' normal forces come from the
// model's contact term, the bonds' axial forces from models/bond.hpp.
#include <memory>
#include <string>
#include <vector>

#include "models/model.hpp"
#include "src/analysis/burr_fit.hpp"
#include "src/analysis/entanglement.hpp"
#include "src/analysis/force_chains.hpp"
#include "src/analysis/staple_forces.hpp"
#include "src/build/builder.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

/// A state listed in a run's states table.
struct SavedState {
  std::string stage;  ///< the stage it was written in
  std::string name;   ///< its file name without the extension ("clawed", "pull_003")
  std::string path;   ///< the file, in the run's folder
  double strain = 0;  ///< the protocol's strain when it was written [-]
  double time = 0;    ///< simulated time [s]
};

/// Reads a state file's spheres and the model's history and contacts into a system and its
/// model (what follows them, a protocol's progress, is not read). InputError for a file that is
/// not a state of this system: another fingerprint, a damaged or cut file.
void read_saved_state(const std::string& path, System& system, Model& model);

/// A run's folder opened for analysis: its scene, the system and model its run builds, and
/// the states it lists. The model refers to the system: a SavedRun is neither copied nor moved.
class SavedRun {
 public:
  /// InputError naming the folder when it holds no run (no scene.resolved.toml), when its
  /// protocol saves no states, or when its states table is missing or lists none.
  explicit SavedRun(const std::string& directory);
  SavedRun(const SavedRun&) = delete;
  SavedRun& operator=(const SavedRun&) = delete;

  /// Reads the state into the system and model (read_saved_state).
  void read(const SavedState& state) { read_saved_state(state.path, built_.system, *model_); }

  const std::string& directory() const { return directory_; }
  const SceneSpec& scene() const { return scene_; }
  const System& system() const { return built_.system; }
  const Model& model() const { return *model_; }
  const std::vector<SavedState>& states() const { return states_; }
  /// The states table's file name (in the folder).
  const std::string& states_table() const { return table_; }
  /// The pinball radius of the entanglement count: twice the largest reference length (a
  /// staple's crown l) of the particles' shapes [m].
  double pinball_radius() const;

 private:
  std::string directory_;
  SceneSpec scene_;
  std::string table_;
  BuiltScene built_;
  std::unique_ptr<Model> model_;
  std::vector<SavedState> states_;
};

/// Whether a strain lies within the states' strains, from the least to the largest.
bool within_states(const std::vector<SavedState>& states, double strain);

/// The indices of the states nearest each strain (a tie goes to the later state, e.g. the
/// clawed pile rather than the poured one at strain 0), ascending and without repeats.
/// InputError naming the strain and the run's range for a strain outside it.
std::vector<std::size_t> states_at(const std::vector<SavedState>& states, const std::vector<double>& strains);

/// What the analysis of one state finds (docs/design.md §9).
struct StateAnalysis {
  analysis::EntanglementResult entanglement;  ///< T_i per staple, T_ave, entangled pairs
  std::vector<int> histogram;                 ///< staples of each T
  std::vector<double> staple_force;           ///< F_i [N], tension positive
  analysis::ForceDistribution distribution;   ///< of x_i = F_i / F_ave
  analysis::BurrFit burr;                     ///< Burr XII fit of the x_i
  analysis::ForceChains chains;               ///< chain staples and chains
};

/// The contacts between staples at the system's state: every sphere contact of two different
/// particles that presses, with its normal force from the model's contact term.
std::vector<analysis::StapleContact> staple_contacts(const System& system, const Model& model);

/// The axial force of every bond at the system's state [N], tension positive.
std::vector<double> bond_axial_forces(const System& system);

/// Entanglement (pinball of the given radius [m]), staple forces, their distribution and Burr
/// fit, and the force chains of the system's state. InputError for a particle that is not a staple.
StateAnalysis analyse_state(const System& system, const Model& model, double pinball_radius);

}  // namespace tangle
