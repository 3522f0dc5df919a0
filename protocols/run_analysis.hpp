#pragma once
// `tangle analyze` of one run (docs/design.md §9): the chosen states of a run's folder analysed
// one after the other (protocols/state_analysis.hpp), the chain staples classified between
// consecutive ones, and the tables, plots and snapshots written to an output folder.
#include <string>
#include <vector>

#include "protocols/state_analysis.hpp"
#include "src/io/run_log.hpp"

namespace tangle {

/// The figures of one analysed state: a row of analysis.csv.
struct StateFigures {
  SavedState state;
  double entanglement_mean = 0;     ///< T_ave
  std::size_t entangled_pairs = 0;
  double force_mean = 0;            ///< F_ave [N]
  double fraction_below_mean = 0;   ///< of the F_i
  double half_force_fraction = 0;   ///< smallest fraction of staples carrying half the tensile force
  analysis::BurrFit burr;           ///< of F_i / F_ave
  std::size_t chain_staples = 0, chains = 0;
  std::size_t born = 0, persistent = 0, dying = 0, transient = 0;  ///< chain staples of each class
};

/// Analyses the states `chosen` (indices into run.states(), ascending) and writes into out_dir
/// (created if missing; the outputs of an earlier analysis there are removed first):
/// analysis.csv (one row per state), staples.csv (T_i, F_i, chain and class of every staple of
/// every state), entanglement_histogram.csv, force_fraction.csv, force_cdf_<state>.csv; with the
/// scene's output.plots their PNGs and T_ave and the chains against strain; with output.vtk a
/// snapshot per state (analysis.pvd) whose spheres carry their staple's T, F, chain and class.
/// Returns the rows of analysis.csv.
std::vector<StateFigures> analyse_run(SavedRun& run, const std::vector<std::size_t>& chosen,
                                      const std::string& out_dir, RunLog& log);

/// The text of a number in an analysis table; empty for a figure that does not exist (NaN).
std::string table_cell(double value);

}  // namespace tangle
