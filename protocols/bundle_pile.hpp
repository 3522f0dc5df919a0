#pragma once
// What the two paths of the bundle test share (docs/design.md §4.3): the progress saved in its
// pile states, the roles of the pile's boundaries (the floor, the side walls, the two claws) and
// what is measured on them, the force series' common columns and the physical part of the
// summary. The explicit stages are in bundle_stages.cpp, the quasi-static pull in
// bundle_pull_quasistatic.cpp.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "models/model.hpp"
#include "protocols/bundle_test.hpp"
#include "src/io/csv.hpp"
#include "src/io/state_file.hpp"
#include "src/io/vtk.hpp"

namespace tangle {

struct RunSetup;

enum class BundleStage : std::int64_t { Pour = 0, Claws = 1, Pull = 2, Done = 3 };
const char* stage_name(BundleStage s);

/// Whether a settling stage settled: not yet, unsettled at its time limit, settled.
enum class Settled : std::int64_t { Pending = -1, No = 0, Yes = 1 };

/// What the run has done, saved in its states.
struct BundleProgress {
  BundleStage stage = BundleStage::Pour;
  double stage_start = 0;             ///< simulated time the stage began [s]
  bool inserting = false;             ///< claws stage: the claws are still entering the pile
  double claws_stop = 0;              ///< when they stop [s]
  double next_sample = 0;             ///< strain of the next row
  double next_snapshot = 0;           ///< strain of the next snapshot
  FailureWatch watch;
  double floor_friction_at_peak = 0;
  Settled settled[2] = {Settled::Pending, Settled::Pending};  ///< pour, claws
  double settle_end[2] = {0, 0};      ///< simulated times the settling stages ended [s]
  double wall[3] = {0, 0, 0};         ///< wall time spent in each stage [s]
  double max_overlap = 0;             ///< largest overlap over d in the pull
  double packing_fraction = 0, pile_height = 0;
  std::int64_t force_rows = 0, stage_rows = 0, state_rows = 0;
  std::vector<VtkSeries::Entry> snapshots;

  void write(StateWriter& out) const;
  void read(StateReader& in);
  /// For a pile state taken up by another run (--from): that run's tables, snapshots and wall
  /// times start empty, the pile's own history (stages, settling, packing) is kept.
  void restart_outputs();
};

/// The pile's boundaries by role, found by the names the protocol gives them.
struct BundleBoundaries {
  std::vector<std::size_t> claw_a, claw_b, side_walls;
  std::size_t floor = 0;

  explicit BundleBoundaries(const BoundaryTerm& term);
  /// Both claws' rods, claw A's first.
  std::vector<std::size_t> claw_rods() const;
  /// The sum of the tangential forces of the floor's contacts, k_t |xi| (capped by mu F_n) [N].
  double floor_friction(const BoundaryTerm& term, double k_t) const;
  /// Whether a chain of touching staples joins a staple touching claw A to one touching claw B.
  bool claws_connected(const System& system, const Model& model) const;
  /// The active walls and the claws as plain geometry, framed around the pile and the claws.
  VtkBoundaries geometry(const BoundaryTerm& term, const BundleSpec& b, double l, double d) const;
};

/// The pile's scales: a staple's weight W and crown l, E l^2, the sphere diameter d and the
/// tangential stiffness k_t of the contacts.
struct BundleScales {
  double weight = 0, l = 0, force_unit = 0, d = 0, k_t = 0;
  BundleScales(const SceneSpec& scene, const BundleSpec& b);
};

/// Where a pile's snapshots and states go, and the tables listing them.
struct BundleOutputs {
  RunSetup& run;
  const BundleSpec& b;
  const BundleBoundaries& roles;
  const BundleScales& scales;
  VtkSeries vtk;

  BundleOutputs(RunSetup& run, const BundleSpec& b, const BundleBoundaries& roles, const BundleScales& scales);
  /// A VTK snapshot (spheres with their forces, the active walls and the claws) labelled `time`,
  /// and its picture titled `title` when `picture` names one; p.snapshots lists them all.
  void snapshot(BundleProgress& p, double time, const std::vector<Vec3>& forces, const std::string& picture,
                const std::string& title);
  /// A pile state (spheres, the model's history and boundaries, the progress) in `file`, listed
  /// in `states` with its stage, strain and time.
  void write_pile_state(BundleProgress& p, CsvTable& states, const std::string& file, double strain, double time);
  /// The end of a pull: bundle_summary.csv (the physical columns, the path's own, the wall times
  /// of the stages), the plot of F against the strain titled with `path`, the result in the log.
  void write_result(const BundleProgress& p, const std::vector<std::pair<std::string, double>>& path_columns,
                    const std::string& path);
};

/// Reads a pile state written after the claws stage into the system and its model and returns
/// its progress; InputError (naming `reader`, who pulls it) for a state of another stage.
BundleProgress read_clawed_pile_state(const std::string& path, System& system, Model& model, const std::string& reader);

/// The columns of bundle_force.csv on both paths, before the path's own.
const std::vector<std::string>& bundle_force_columns();

/// The physical part of bundle_summary.csv: shape, pile, strength, failure, overlap.
std::vector<std::pair<std::string, double>> bundle_result(const SceneSpec& scene, const BundleSpec& b,
                                                          const BundleProgress& p, double weight);
/// The run log's line of the result.
std::string bundle_result_text(const BundleProgress& p, double force_unit);

}  // namespace tangle
