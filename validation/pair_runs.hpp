#pragma once
// Pair-test runs of the validation studies: each one a `tangle run` process on the default
// pair scene with overrides, its outcome read back from its outputs (strength, F(u), wall time,
// or the diagnosis it stopped with). Runs of the same resolved scene are shared between studies.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/io/process.hpp"
#include "src/io/run_log.hpp"

namespace tangle::validation {

/// How a run ended.
enum class Outcome {
  Converged,   ///< exit 0: the protocol ran to its end (B released or the largest extension)
  Stopped,     ///< exit 1: the run stopped with a diagnosis (kept in PairRun::diagnosis)
  Refused,     ///< exit 2: the scene was refused as input (a named key)
  TimedOut,    ///< killed at the study's time limit
  Crashed,     ///< any other end (a signal): never acceptable
};

/// "converged", "stopped", ...
const char* outcome_name(Outcome outcome);

struct PairRun {
  std::string dir;                  ///< the run's output folder
  std::vector<std::string> sets;    ///< its overrides of the default pair scene
  Outcome outcome = Outcome::Crashed;
  std::string diagnosis;            ///< the message a stopped or refused run ended with
  double strength = 0;              ///< largest pulling force [N] (0 unless converged)
  double u_peak_over_l = 0;         ///< extension at the strength
  double wall_seconds = 0;          ///< wall time of the process [s]
  double work = 0;                  ///< explicit steps or quasi-static Newton iterations
  bool finite_outputs = true;       ///< no "nan" or "inf" in any CSV it wrote
  std::vector<double> u_over_l, force;  ///< the F(u) series [-], [N] (also of a stopped run)
  std::string command;              ///< the `tangle run` command that reproduces it
  std::map<std::string, double> summary;  ///< pair_summary.csv (converged runs)

  bool converged() const { return outcome == Outcome::Converged; }
};

/// Relative difference |value / reference - 1|.
double relative_error(double value, double reference);

/// RMS difference of F(u) from the reference's F(u) over the reference's samples up to its
/// peak (the run's F linearly interpolated there), over the reference strength. NaN when the
/// run's series does not reach the reference's peak extension.
double rms_curve_error(const PairRun& run, const PairRun& reference);

/// Runs pair tests as child processes of the tangle binary, each in OUT/runs/NNN. One at a
/// time by default; with a plan, the runs a study will ask for are collected first and then run
/// `jobs` at a time (each on its own core when jobs <= cores: their wall times stay comparable).
class PairRunner {
 public:
  PairRunner(std::string executable, std::string out_dir, double time_limit_s, int jobs, RunLog& log);

  /// The run of the default pair scene with these overrides (VTK, plots and snapshots off);
  /// runs of the same resolved scene are run once. Overrides the scene loader refuses give a
  /// Refused run with its message, without a process. While planning, a run not yet made is
  /// only recorded, and a placeholder (outcome Crashed, no data) is returned.
  const PairRun& run(const std::vector<std::string>& sets);

  /// From now on, runs are recorded instead of made.
  void begin_plan() { planning_ = true; }
  /// Makes every recorded run, `jobs` at a time, with progress in the log; ends the plan.
  void run_plan();

  /// The staple of the scene these overrides give: its mass (times solver.mass_scale) [kg]
  /// and its sphere diameter [m].
  struct Staple {
    double mass, diameter;
  };
  static Staple staple(const std::vector<std::string>& sets);

  int runs() const { return static_cast<int>(cache_.size()); }
  int jobs() const { return jobs_; }
  /// The tangle binary the runs use, the report's folder and the time limit of a run [s]
  /// (for studies that run other protocols).
  const std::string& executable() const { return executable_; }
  const std::string& out_dir() const { return out_dir_; }
  double time_limit() const { return time_limit_; }

 private:
  /// A new run's folder and command; the run is kept in the cache under `key`.
  PairRun& add(const std::string& key, const std::vector<std::string>& sets);
  /// Starts the run's process.
  RunningProcess start(const PairRun& run) const;
  /// Reads the outputs of an ended run and logs its outcome.
  void finish(PairRun& run, const ProcessEnd& end);

  std::string executable_, out_dir_;
  double time_limit_;
  int jobs_;
  RunLog& log_;
  bool planning_ = false;
  std::map<std::string, std::unique_ptr<PairRun>> cache_;  ///< by resolved scene
  std::vector<PairRun*> planned_;
};

}  // namespace tangle::validation
