#pragma once
// Protocols (docs/design.md §4, §8.2): what a test places, drives, measures and stops on. A
// protocol owns its scene section and its keys, adds its particles, groups and boundaries to
// the scene, names the load parameter the quasi-static path steps, and runs its loop on either
// solution path through the path-independent SolutionPath (solution_path.hpp). The protocols
// are a table (protocols()): a new one is one file and one row in protocol.cpp; nothing
// outside its file knows its particles or groups.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "src/scene/scene.hpp"
#include "src/scene/schema.hpp"

namespace tangle {

struct RunSetup;

/// The load parameter lambda [m] of a protocol: prescribed groups move by rate_g lambda, so
/// on the explicit path, where lambda grows at `rate` [m/s], a group of velocity v_g has
/// rate_g = v_g / rate. The quasi-static path steps lambda in increments given over `length`.
struct LoadParameter {
  double rate = 0;       ///< d lambda / dt of the explicit drive [m/s]
  double length = 0;     ///< the length l increments and extensions are normalised by [m]
  double ramp_time = 0;  ///< the explicit rate is reached smoothly over this time [s]
};

/// What a sweep reads of a protocol's run: the one-row summary file, the figures it shows per
/// case and the figure it plots.
struct SweepSummary {
  std::string file;                  ///< in the run's folder, e.g. "pair_summary.csv"
  std::vector<std::string> figures;  ///< columns copied into the sweep summary
  std::string plotted;               ///< the column plotted against the first parameter
  std::string plotted_label;         ///< its axis label
};

/// How far a run can go, bounding its work before it starts: the longest simulated time on the
/// explicit path and the largest load parameter (over l) on the quasi-static path, with the
/// keys that set them, named when the work is refused.
struct RunExtent {
  double time = 0;   ///< [s]
  double load = 0;   ///< [-]; 0 when the protocol has no load parameter
  std::string keys;  ///< e.g. "pair_test.max_extension and pair_test.pull_speed"
};

class Protocol {
 public:
  virtual ~Protocol() = default;
  /// The scene section that selects it ("pair_test"); empty for the run without a protocol.
  virtual std::string section() const = 0;
  /// Declares its section and keys.
  virtual void add_keys(schema::Schema& schema) const = 0;
  /// Checks the scene beyond the keys' bounds and adds the protocol's particles, groups and
  /// boundaries. Throws InputError naming the key.
  virtual void place(SceneSpec& scene) const = 0;
  /// How far its run can go (the work bound checked before a run starts).
  virtual RunExtent extent(const SceneSpec& scene) const = 0;
  /// Its load parameter; none: the protocol cannot run on the quasi-static path.
  virtual std::optional<LoadParameter> load(const SceneSpec& scene) const = 0;
  /// The boundaries its load parameter moves on the quasi-static path, by name, each with its
  /// displacement per unit load (the groups' drive comes from their velocities).
  virtual std::vector<std::pair<std::string, Vec3>> driven_boundaries(const SceneSpec&) const { return {}; }
  /// Runs it on the built scene and its solution path; returns the exit code. Throws
  /// InvariantError (with a diagnosis) for a failed run, after writing what it recorded.
  virtual int run(RunSetup& run) const = 0;
  /// Parameter aliases of a sweep (name -> scene key), beyond the generic mu.
  virtual std::vector<std::pair<std::string, std::string>> sweep_aliases(const SceneSpec& scene) const = 0;
  /// What a sweep reads of one case; an empty file: nothing (the sweep keeps the exit status).
  virtual SweepSummary sweep_summary() const = 0;
  /// Whether it writes checkpoints and can start from a state file (--resume, --from).
  virtual bool starts_from_states() const { return false; }
  /// The table in the run's folder listing the states it saves for analysis (columns stage,
  /// strain, time_s, file: one row per state file, in the order written); empty: none.
  virtual std::string states_table() const { return ""; }
};

/// The table of protocols; the run without a protocol is the last row.
const std::vector<const Protocol*>& protocols();
/// The protocol of a scene: the one whose section it has (InputError naming both when it has
/// two), or the run without a protocol.
const Protocol& protocol_of(const SceneSpec& scene);

}  // namespace tangle
