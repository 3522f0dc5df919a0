#pragma once
// `tangle sweep`: a scene run over the cartesian product of parameter values, each
// combination as its own `tangle run` process, with a summary table and plot.
#include <string>
#include <vector>

namespace tangle {

/// The sweep's summary in its folder: one row per case, the parameters' values first, then its
/// status ("ok" or "failed"), folder, reason and the protocol's figures.
inline constexpr const char* kSweepSummaryFile = "sweep_summary.csv";

struct SweepRequest {
  std::string scene_file;
  std::vector<std::string> params;  ///< "NAME=v1,v2,..."; NAME a scene key or theta / mu / rate
  std::vector<std::string> sets;    ///< overrides applied to every combination
  std::string out_dir = "out/sweep";
  int jobs = 1;
  std::string executable;           ///< the tangle binary to run for each combination
};

/// Validates every combination first (InputError on a bad parameter), then runs them with up
/// to `jobs` processes at once. Writes OUT/sweep_summary.csv (one row per combination, with its
/// folder; a failed one with its reason), OUT/sweep_strength.csv and .png (the protocol's
/// plotted figure against the first parameter), and with a parameter named `seed`
/// OUT/sweep_over_seeds.csv and .png (mean, spread and range over the seeds).
/// Returns 0 when every combination succeeded, 1 otherwise.
int run_sweep(const SweepRequest& request);

}  // namespace tangle
