#pragma once
// The bundle tensile test (docs/design.md §4.3): N staples poured into a box and settled under
// gravity, two claws of vertical rods lowered into the pile and settled again, the side walls
// removed, the claws pulled apart along x until the bundle fails. The protocol (bundle_test.cpp)
// places the staples, walls and claws; the staged run (bundle_stages.cpp) drives them and
// writes the series, the pictures and the checkpoints.
#include <cstdint>
#include <string>

#include "src/build/insertion.hpp"
#include "src/scene/scene.hpp"

namespace tangle {

struct RunSetup;

/// The table of the pile states a bundle run writes (Protocol::states_table).
inline constexpr const char* kBundleStatesTable = "bundle_states.csv";

/// Why a pull ended.
enum class BundleFailure : std::int64_t { None = 0, ForceLost = 1, PathLost = 2 };

/// The failure criterion of a pull, robust to its jagged force: the bundle holds while a chain
/// of contacts joins the claws and the force is at least `fraction` of the peak so far; it has
/// failed once it has not held over `window` of further strain, from the strain where it last
/// stopped holding. Short dips and lost contacts that come back are no failure.
struct FailureWatch {
  double fraction = 0, window = 0;
  double peak = 0, strain_at_peak = 0;  ///< the largest force so far [N] and its strain
  double below_since = -1;              ///< strain since which the bundle has not held; -1: it holds
  BundleFailure failure = BundleFailure::None;
  double strain_at_failure = 0;
  /// Records a row of the pull; returns whether the bundle has failed.
  bool add(double strain, double force, bool connected);
};

/// The [bundle_test] section.
struct BundleSpec {
  std::string shape;
  int count = 0;            ///< staples
  std::uint64_t seed = 0;   ///< of the insertion
  Vec3 box;                 ///< inner size of the box (x, y, height) [m]; floor at z = 0, centred on x = y = 0
  bool rain = false;        ///< insert in a column above the box instead of in the box
  double rain_height = 0;   ///< height of the rain column over the box height [-]
  double gap = 0;           ///< least gap between staples at insertion, over d [-]
  double weight_ratio = 0;  ///< E l^2 / (m g) [-]
  double pour_damping = 0;  ///< Cundall alpha while pouring and settling [-]
  double settle_energy = 0; ///< settled: mean kinetic energy per staple below this times W d [-]
  double settle_force = 0;  ///< settled: largest net force on a staple below this times W [-]
  double settle_time = 0;   ///< longest settling stage, in free-fall times of the box height [-]
  int claw_rods = 0;        ///< rods per claw
  double claw_radius = 0;   ///< [m]
  double claw_separation = 0;  ///< distance between the two claws' rows, L0 [m]
  bool claws_grown = false; ///< the claws grow in place (else they are lowered from above)
  double claw_speed = 0;    ///< speed at which the claws enter the pile (surface or tip) [m/s]
  double claw_clearance = 0;   ///< height of the claws' tips above the floor at the end [m]
  double claw_stop_overlap = 0;  ///< a lowered rod stops, a growing one pauses, pressing a sphere this far, over d [-]
  double pull_speed = 0;    ///< rate of the claw separation [m/s]
  double pull_damping = 0;  ///< Cundall alpha while pulling [-]
  double ramp_strain = 0;   ///< the pull speed is reached over this strain [-]
  double sample_strain = 0; ///< strain between rows of the force series [-]
  double max_strain = 0;    ///< the pull stops there at the latest [-]
  double failure_fraction = 0;  ///< failed: force below this fraction of the peak ...
  double failure_strain = 0;    ///< ... (or no load path between the claws) over this strain [-]
  double snapshot_strain = 0;   ///< strain between snapshots of the pull [-]
  double checkpoint_interval = 0;  ///< wall time between checkpoints [s]
  bool until_clawed = false;  ///< the run ends once the clawed pile is saved

  explicit BundleSpec(const ValueTable& t);

  /// The insertion region: the box, or the rain column above it [m].
  Box insertion_region() const;
  /// Height of the claws' tips when they start, above everything inserted [m].
  double claw_start_height(double sphere_diameter) const;
  /// Time over which the pull reaches its speed (ramp_strain of the separation L0) [s].
  double pull_ramp_time() const { return 2 * ramp_strain * claw_separation / pull_speed; }
  /// Longest time grown claws may take to reach their radius: four times claw_radius /
  /// claw_speed, the time without pauses [s].
  double claw_growth_limit() const { return 4 * claw_radius / claw_speed; }
  /// Time the pull takes to max_strain, its ramp included [s].
  double pull_time() const { return (max_strain + ramp_strain) * claw_separation / pull_speed; }
  /// The scene's failure criterion over the progress of a pull so far (none: a fresh pull).
  FailureWatch failure_watch(const FailureWatch& so_far = {}) const {
    FailureWatch w = so_far;
    w.fraction = failure_fraction;
    w.window = failure_strain;
    return w;
  }
};

/// The weight W of one staple that the weight ratio sets, E l^2 / ratio [N], and the crown l.
double staple_weight(const SceneSpec& scene, const BundleSpec& b);

/// Runs the stages on the explicit path (bundle_stages.cpp); returns the exit code.
int run_bundle_stages(RunSetup& run, const BundleSpec& spec);
/// Pulls a clawed pile state on the quasi-static path (bundle_pull_quasistatic.cpp); returns
/// the exit code.
int run_bundle_pull_quasistatic(RunSetup& run, const BundleSpec& spec);

}  // namespace tangle
