#include "protocols/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "src/core/text.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "src/io/output_folder.hpp"
#include "src/io/plot.hpp"
#include "src/io/vtk.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;

/// A state with what its analysis found.
struct AnalysedState {
  SavedState state;
  StateAnalysis analysis;
};

/// A staple's part in the chains of a state: none, or the class of a chain staple
/// (docs/design.md §9). The numbers are the snapshots' chain_class field.
enum class StapleClass : int { None = 0, Born = 1, Persistent = 2, Dying = 3, Transient = 4 };

const char* class_name(StapleClass c) {
  static const char* names[] = {"none", "born", "persistent", "dying", "transient"};
  return names[static_cast<int>(c)];
}

StapleClass staple_class(analysis::ChainClass c) {
  switch (c) {
    case analysis::ChainClass::Born: return StapleClass::Born;
    case analysis::ChainClass::Persistent: return StapleClass::Persistent;
    case analysis::ChainClass::Dying: return StapleClass::Dying;
    case analysis::ChainClass::Transient: return StapleClass::Transient;
  }
  return StapleClass::None;
}

/// The class of every staple in every state, the chain staples classified against the states
/// before and after them.
std::vector<std::vector<StapleClass>> staple_classes(const std::vector<AnalysedState>& states, std::size_t staples) {
  std::vector<std::vector<int>> chain_staples;
  for (const AnalysedState& s : states) chain_staples.push_back(s.analysis.chains.staples);
  const std::vector<std::vector<analysis::ChainClass>> classes = analysis::classify_chain_staples(chain_staples);
  std::vector<std::vector<StapleClass>> out(states.size(), std::vector<StapleClass>(staples, StapleClass::None));
  for (std::size_t k = 0; k < states.size(); ++k)
    for (std::size_t c = 0; c < chain_staples[k].size(); ++c) out[k][chain_staples[k][c]] = staple_class(classes[k][c]);
  return out;
}

/// The chain of each staple, numbered as the state's chains are ranked (largest first); -1 for
/// a staple in none.
std::vector<int> chain_of_staples(const analysis::ForceChains& chains, std::size_t staples) {
  std::vector<int> chain(staples, -1);
  for (std::size_t c = 0; c < chains.chains.size(); ++c)
    for (int staple : chains.chains[c]) chain[staple] = static_cast<int>(c);
  return chain;
}

StateFigures figures_of(const AnalysedState& s, const std::vector<StapleClass>& classes) {
  const StateAnalysis& a = s.analysis;
  StateFigures f;
  f.state = s.state;
  f.entanglement_mean = a.entanglement.mean;
  f.entangled_pairs = a.entanglement.pairs.size();
  f.force_mean = a.distribution.mean;
  f.fraction_below_mean = a.distribution.fraction_below_mean;
  f.half_force_fraction = a.distribution.half_force_fraction;
  f.burr = a.burr;
  f.chain_staples = a.chains.staples.size();
  f.chains = a.chains.chains.size();
  for (StapleClass c : classes) {
    f.born += c == StapleClass::Born;
    f.persistent += c == StapleClass::Persistent;
    f.dying += c == StapleClass::Dying;
    f.transient += c == StapleClass::Transient;
  }
  return f;
}

/// Whether the fit gave parameters (it may give them without converging).
bool has_burr_parameters(const analysis::BurrFit& fit) {
  const analysis::BurrParameters& p = fit.parameters;
  return std::isfinite(p.alpha) && std::isfinite(p.c) && std::isfinite(p.k);
}

const std::vector<std::string> kSummaryColumns = {
    "state",          "stage",         "strain",          "time_s",        "T_ave",
    "entangled_pairs", "F_ave_N",      "fraction_below_mean", "half_force_fraction", "burr_alpha",
    "burr_c",         "burr_k",        "burr_alpha_sd",   "burr_c_sd",     "burr_k_sd",
    "burr_rms",       "burr_samples",  "burr_converged",  "chain_staples", "chains",
    "born",           "persistent",    "dying",           "transient"};

/// analysis.csv: one row per state.
void write_summary_table(const std::string& path, const std::vector<StateFigures>& figures) {
  CsvTable table(path, kSummaryColumns);
  for (const StateFigures& f : figures) {
    const analysis::BurrFit& b = f.burr;
    auto count = [](std::size_t n) { return std::to_string(n); };
    table.add_text_row({f.state.name, f.state.stage, table_cell(f.state.strain), table_cell(f.state.time),
                        table_cell(f.entanglement_mean), count(f.entangled_pairs), table_cell(f.force_mean),
                        table_cell(f.fraction_below_mean), table_cell(f.half_force_fraction),
                        table_cell(b.parameters.alpha), table_cell(b.parameters.c), table_cell(b.parameters.k),
                        table_cell(b.deviation.alpha), table_cell(b.deviation.c), table_cell(b.deviation.k),
                        table_cell(b.rms_residual), count(b.samples_used), b.converged ? "1" : "0",
                        count(f.chain_staples), count(f.chains), count(f.born), count(f.persistent), count(f.dying),
                        count(f.transient)});
  }
  table.flush();
}

/// staples.csv: T_i, F_i, chain and class of every staple of every state.
void write_staple_table(const std::string& path, const std::vector<AnalysedState>& states,
                        const std::vector<std::vector<StapleClass>>& classes) {
  CsvTable table(path, {"state", "strain", "staple", "T", "F_N", "chain", "class"});
  for (std::size_t k = 0; k < states.size(); ++k) {
    const StateAnalysis& a = states[k].analysis;
    const std::vector<int> chain = chain_of_staples(a.chains, classes[k].size());
    for (std::size_t i = 0; i < classes[k].size(); ++i)
      table.add_text_row({states[k].state.name, table_cell(states[k].state.strain), std::to_string(i),
                          std::to_string(a.entanglement.count[i]), table_cell(a.staple_force[i]),
                          std::to_string(chain[i]), class_name(classes[k][i])});
  }
  table.flush();
}

std::vector<std::string> state_names(const std::vector<AnalysedState>& states) {
  std::vector<std::string> names;
  for (const AnalysedState& s : states) names.push_back(s.state.name);
  return names;
}

/// entanglement_histogram.csv: the number of staples of each T, a column per state.
void write_histogram_table(const std::string& path, const std::vector<AnalysedState>& states) {
  std::vector<std::string> columns = {"T"};
  const std::vector<std::string> names = state_names(states);
  columns.insert(columns.end(), names.begin(), names.end());
  std::size_t rows = 0;
  for (const AnalysedState& s : states) rows = std::max(rows, s.analysis.histogram.size());
  CsvTable table(path, columns);
  for (std::size_t t = 0; t < rows; ++t) {
    std::vector<std::string> row = {std::to_string(t)};
    for (const AnalysedState& s : states)
      row.push_back(std::to_string(t < s.analysis.histogram.size() ? s.analysis.histogram[t] : 0));
    table.add_text_row(row);
  }
  table.flush();
}

/// force_fraction.csv: the share of the tensile force carried by the most loaded staples
/// against their fraction, a column per state (empty for a state without tension).
void write_force_fraction_table(const std::string& path, const std::vector<AnalysedState>& states,
                                std::size_t staples) {
  std::vector<std::string> columns = {"staple_fraction"};
  const std::vector<std::string> names = state_names(states);
  columns.insert(columns.end(), names.begin(), names.end());
  CsvTable table(path, columns);
  for (std::size_t k = 0; k <= staples; ++k) {
    std::vector<std::string> row = {table_cell(double(k) / double(std::max<std::size_t>(1, staples)))};
    for (const AnalysedState& s : states) {
      const std::vector<double>& share = s.analysis.distribution.force_fraction;
      row.push_back(k < share.size() ? table_cell(share[k]) : "");
    }
    table.add_text_row(row);
  }
  table.flush();
}

/// force_cdf_<state>.csv: the positive F_i / F_ave ascending, the plotting positions
/// (i - 1/2) / n the Burr XII fit is fitted to, and the fitted CDF there. Returns false,
/// writing nothing, when no staple is in tension relative to F_ave > 0.
bool write_force_cdf(const std::string& path, const StateAnalysis& a) {
  std::vector<double> positive;
  for (double x : a.distribution.x)
    if (x > 0) positive.push_back(x);
  if (positive.empty()) return false;
  CsvTable table(path, {"F_over_F_ave", "empirical_cdf", "burr_cdf"});
  const bool fitted = has_burr_parameters(a.burr);
  const double n = static_cast<double>(positive.size());
  for (std::size_t i = 0; i < positive.size(); ++i)
    table.add_text_row({table_cell(positive[i]), table_cell((i + 0.5) / n),
                        fitted ? table_cell(analysis::burr_cdf(positive[i], a.burr.parameters)) : ""});
  table.flush();
  return true;
}

/// The PNGs of the tables: T_ave and the chains against strain, the histograms of T, the
/// force-fraction curves and each state's CDF with its Burr fit.
void draw_plots(const std::string& out, const std::vector<AnalysedState>& states,
                const std::vector<std::string>& cdf_states, RunLog& log) {
  const std::string summary = out + "/analysis.csv";
  const std::vector<std::string> names = state_names(states);
  draw_plot_logged({summary, out + "/entanglement_over_strain.png", "strain", {"T_ave"}, "Mean entanglement",
                    "strain", "T_ave", true},
                   log);
  draw_plot_logged({summary, out + "/chains_over_strain.png", "strain", {"chains", "chain_staples"}, "Force chains",
                    "strain", "count", true},
                   log);
  draw_plot_logged({out + "/entanglement_histogram.csv", out + "/entanglement_histogram.png", "T", names,
                    "Entanglement", "T, staples entangled with a staple", "staples", true},
                   log);
  draw_plot_logged({out + "/force_fraction.csv", out + "/force_fraction.png", "staple_fraction", names,
                    "Share of the tensile force", "fraction of the staples, most loaded first",
                    "fraction of the tensile force"},
                   log);
  for (const std::string& name : cdf_states)
    draw_plot_logged({out + "/force_cdf_" + name + ".csv", out + "/force_cdf_" + name + ".png", "F_over_F_ave",
                      {"empirical_cdf", "burr_cdf"}, "Staple forces, " + name, "F / F_ave", "P(F / F_ave)", true},
                     log);
}

/// T, F, chain and class of each sphere's staple, as point fields of a snapshot.
std::vector<VtkPointField> point_fields(const System& system, const StateAnalysis& a,
                                        const std::vector<StapleClass>& classes) {
  const std::vector<int> chain = chain_of_staples(a.chains, classes.size());
  std::vector<VtkPointField> fields = {{"T", {}}, {"F_N", {}}, {"chain", {}}, {"chain_class", {}}};
  for (int p : system.spheres.particle) {
    fields[0].values.push_back(a.entanglement.count[p]);
    fields[1].values.push_back(a.staple_force[p]);
    fields[2].values.push_back(chain[p]);
    fields[3].values.push_back(static_cast<int>(classes[p]));
  }
  return fields;
}

/// analysis.pvd and a snapshot per state, each state read again for its sphere positions.
void write_snapshots(SavedRun& run, const std::vector<AnalysedState>& states,
                     const std::vector<std::vector<StapleClass>>& classes, const std::string& out, RunLog& log) {
  VtkSeries series(out, "analysis");
  for (std::size_t k = 0; k < states.size(); ++k) {
    run.read(states[k].state);
    series.add(states[k].state.time, run.system(), {}, {}, point_fields(run.system(), states[k].analysis, classes[k]));
  }
  log.info("snapshots: " + out + "/analysis.pvd (point fields T, F_N, chain, chain_class)");
}

/// Removes the tables, plots and snapshots an earlier analysis wrote in the folder, so that none
/// of a state no longer chosen is left beside the new ones.
void remove_previous_analysis(const std::string& out) {
  static const char* const kPrefixes[] = {"analysis", "staples", "entanglement_", "force_fraction", "force_cdf_",
                                          "chains_"};
  std::vector<fs::path> old;
  for (const fs::directory_entry& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || !is_run_output(name)) continue;
    for (const char* prefix : kPrefixes)
      if (name.rfind(prefix, 0) == 0) old.push_back(e.path());
  }
  for (const fs::path& p : old) fs::remove(p);
}

/// Each chosen state read and analysed, with a log line of its figures.
std::vector<AnalysedState> analyse_states(SavedRun& run, const std::vector<std::size_t>& chosen, RunLog& log) {
  const double pinball = run.pinball_radius();
  log.info(format("analysis of %zu states of %s: %zu staples, pinball radius %.4g m", chosen.size(),
                  run.directory().c_str(), run.system().particles.size(), pinball));
  std::vector<AnalysedState> states;
  for (std::size_t k : chosen) {
    const double start = wall_seconds();
    const SavedState& state = run.states().at(k);
    run.read(state);
    states.push_back({state, analyse_state(run.system(), run.model(), pinball)});
    const StateAnalysis& a = states.back().analysis;
    log.info(format("  %s (%s, strain %.4g): T_ave %.4g, F_ave %.4g N, %zu chains of %zu staples; %.3g s",
                    state.name.c_str(), state.stage.c_str(), state.strain, a.entanglement.mean, a.distribution.mean,
                    a.chains.chains.size(), a.chains.staples.size(), wall_seconds() - start));
  }
  return states;
}

}  // namespace

std::string table_cell(double value) { return std::isfinite(value) ? format_number(value) : ""; }

std::vector<StateFigures> analyse_run(SavedRun& run, const std::vector<std::size_t>& chosen,
                                      const std::string& out_dir, RunLog& log) {
  ensure_directory(out_dir);
  remove_previous_analysis(out_dir);
  const std::vector<AnalysedState> states = analyse_states(run, chosen, log);
  const std::size_t staples = run.system().particles.size();
  const std::vector<std::vector<StapleClass>> classes = staple_classes(states, staples);
  std::vector<StateFigures> figures;
  for (std::size_t k = 0; k < states.size(); ++k) figures.push_back(figures_of(states[k], classes[k]));

  write_summary_table(out_dir + "/analysis.csv", figures);
  write_staple_table(out_dir + "/staples.csv", states, classes);
  write_histogram_table(out_dir + "/entanglement_histogram.csv", states);
  write_force_fraction_table(out_dir + "/force_fraction.csv", states, staples);
  std::vector<std::string> cdf_states;
  for (const AnalysedState& s : states)
    if (write_force_cdf(out_dir + "/force_cdf_" + s.state.name + ".csv", s.analysis)) cdf_states.push_back(s.state.name);
  log.info("tables: " + out_dir + "/analysis.csv, staples.csv, entanglement_histogram.csv, force_fraction.csv, " +
           std::to_string(cdf_states.size()) + " force_cdf_*.csv");
  if (run.scene().output.plots) draw_plots(out_dir, states, cdf_states, log);
  if (run.scene().output.vtk) write_snapshots(run, states, classes, out_dir, log);
  return figures;
}

}  // namespace tangle
