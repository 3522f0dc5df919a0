#pragma once
// `tangle sweep`: a scene run over the cartesian product of parameter values, each
// combination as its own `tangle run` process, with a summary table and plot.
#include <string>
#include <vector>

#include "src/io/output_folder.hpp"

namespace tangle {

/// The sweep's summary in its folder: one row per case, the parameters' values first, then its
/// status ("ok", "failed", "interrupted" or "pending"), folder, reason and the protocol's
/// figures. Written again each time a case ends.
inline constexpr const char* kSweepSummaryFile = "sweep_summary.csv";

struct SweepRequest {
  std::string scene_file;
  std::vector<std::string> params;  ///< "NAME=v1,v2,..."; NAME a scene key or theta / mu / rate
  std::vector<std::string> sets;    ///< overrides applied to every combination
  std::string out_dir = "out/sweep";
  int jobs = 1;
  /// Fresh: a folder holding another sweep is refused; Clean: every case runs again; Resume:
  /// the stopped sweep in the folder goes on (see run_sweep).
  OutputFolder folder = OutputFolder::Fresh;
  std::string executable;           ///< the tangle binary to run for each combination
};

/// Validates every combination first (InputError on a bad parameter), then runs them with up
/// to `jobs` processes at once, each in OUT/NAME=VALUE_NAME=VALUE... Writes OUT/sweep_summary.csv
/// (one row per combination, with its folder; a failed one with its reason), OUT/sweep_strength.csv
/// and .png (the protocol's plotted figure against the first parameter), and with a parameter
/// named `seed` OUT/sweep_over_seeds.csv and .png (mean, spread and range over the seeds).
/// SIGINT or SIGTERM is passed on to the running cases, which write their checkpoints; the
/// sweep then writes its tables so far and returns kExitInterrupted. Resumed, the cases that
/// ended are kept, the interrupted ones go on from their checkpoints (`tangle run --resume`)
/// and the others run; a case folder holding a run of another scene is refused (InputError).
/// Returns 0 when every combination succeeded, 1 otherwise.
int run_sweep(const SweepRequest& request);

}  // namespace tangle
