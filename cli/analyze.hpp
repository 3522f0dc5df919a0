#pragma once
// `tangle analyze`: the analysis of a run's saved states (protocols/run_analysis.hpp), or of
// each case of a sweep with its figures gathered against every swept parameter.
#include <string>
#include <vector>

namespace tangle {

struct AnalyzeRequest {
  std::string run_dir;          ///< a run's folder, or a sweep's
  std::string out_dir;          ///< empty: RUN_DIR/analysis
  std::vector<double> strains;  ///< --at: the states nearest these strains; empty: every state of
                                ///< a run, strain 0 of each case of a sweep
};

/// Analyses a run folder (analyse_run), or a sweep folder (one holding sweep_summary.csv): each
/// case that ran into OUT/CASE (the case's folder name), and OUT/analysis_over_<param>.csv and
/// .png with T_ave, F_ave and the chains of each case at each strain. A case whose states do
/// not reach a strain has empty cells there. Writes OUT/analysis.log. Returns 0; InputError for a folder without
/// states, a state of another system, or (for a run) a strain outside its states.
int run_analysis(const AnalyzeRequest& request);

}  // namespace tangle
