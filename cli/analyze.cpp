#include "cli/analyze.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <optional>

#include "cli/sweep.hpp"
#include "protocols/run_analysis.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "src/io/plot.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;

std::string output_folder(const AnalyzeRequest& r) { return r.out_dir.empty() ? r.run_dir + "/analysis" : r.out_dir; }

/// One run: every state, or those nearest the strains asked for.
int analyse_single_run(const AnalyzeRequest& r) {
  SavedRun run(r.run_dir);
  std::vector<std::size_t> chosen(run.states().size());
  std::iota(chosen.begin(), chosen.end(), 0);
  if (!r.strains.empty()) chosen = states_at(run.states(), r.strains);
  const std::string out = output_folder(r);
  ensure_directory(out);
  RunLog log(out + "/analysis.log");
  analyse_run(run, chosen, out, log);
  return 0;
}

/// A case of a sweep as its summary lists it, and its figures at each strain once analysed.
struct SweepCase {
  std::vector<std::string> values;                 ///< of the parameters
  std::string name;                                ///< its folder, in the sweep's folder
  bool ran = false;                                ///< its run succeeded
  std::vector<std::optional<StateFigures>> at;     ///< the state nearest each strain, if reached
};

struct Sweep {
  std::vector<std::string> parameters;
  std::vector<SweepCase> cases;
  bool plots = false;  ///< a case's scene asks for plots
};

/// The parameters (the columns before `status`) and cases of a sweep's summary.
Sweep read_sweep(const std::string& directory) {
  const std::string path = directory + "/" + kSweepSummaryFile;
  const CsvRows summary = read_csv(path);
  const int status = summary.column("status"), folder = summary.column("folder");
  if (status < 0 || folder < 0) throw InputError("sweep summary " + path + ": no status or folder column");
  Sweep sweep;
  sweep.parameters.assign(summary.columns.begin(), summary.columns.begin() + status);
  for (const std::vector<std::string>& row : summary.rows) {
    SweepCase c;
    c.values.assign(row.begin(), row.begin() + std::min<std::size_t>(row.size(), status));
    c.name = fs::path(row.at(folder)).filename().string();
    c.ran = row.at(status) == "ok";
    sweep.cases.push_back(std::move(c));
  }
  return sweep;
}

/// Analyses a case at the strains its states reach (the others are logged and left empty).
void analyse_case(const std::string& sweep_dir, const std::vector<double>& strains, const std::string& out,
                  SweepCase& c, bool& plots, RunLog& log) {
  c.at.assign(strains.size(), std::nullopt);
  SavedRun run(sweep_dir + "/" + c.name);
  plots = plots || run.scene().output.plots;
  std::vector<double> reached;
  for (double s : strains)
    if (within_states(run.states(), s)) reached.push_back(s);
    else log.warn(c.name + ": its states do not reach strain " + number_text(s));
  if (reached.empty()) return;
  const std::vector<std::size_t> chosen = states_at(run.states(), reached);
  const std::vector<StateFigures> figures = analyse_run(run, chosen, out + "/" + c.name, log);
  for (std::size_t i = 0; i < strains.size(); ++i) {
    if (!within_states(run.states(), strains[i])) continue;
    const std::size_t state = states_at(run.states(), {strains[i]}).front();
    c.at[i] = figures[std::find(chosen.begin(), chosen.end(), state) - chosen.begin()];
  }
}

/// analysis_over_<param>.csv and .png: each case's parameters, the first the one named, and its
/// state's strain, T_ave, F_ave and chains at each strain; T_ave against the parameter.
void write_over_parameter(const std::string& out, const Sweep& sweep, std::size_t param,
                          const std::vector<double>& strains, RunLog& log) {
  std::vector<std::size_t> order = {param};
  for (std::size_t p = 0; p < sweep.parameters.size(); ++p)
    if (p != param) order.push_back(p);
  std::vector<std::string> columns, plotted;
  for (std::size_t p : order) columns.push_back(sweep.parameters[p]);
  for (double s : strains) {
    const std::string at = " at " + number_text(s);
    columns.insert(columns.end(), {"state_strain" + at, "T_ave" + at, "F_ave_N" + at, "chains" + at});
    plotted.push_back("T_ave" + at);
  }
  const std::string name = "analysis_over_" + sweep.parameters[param];
  CsvTable table(out + "/" + name + ".csv", columns);
  for (const SweepCase& c : sweep.cases) {
    std::vector<std::string> row;
    for (std::size_t p : order) row.push_back(p < c.values.size() ? c.values[p] : "");
    for (std::size_t i = 0; i < strains.size(); ++i) {
      const std::optional<StateFigures>& f = i < c.at.size() ? c.at[i] : std::nullopt;
      if (!f) row.insert(row.end(), 4, "");
      else row.insert(row.end(), {table_cell(f->state.strain), table_cell(f->entanglement_mean),
                                  table_cell(f->force_mean), std::to_string(f->chains)});
    }
    table.add_text_row(row);
  }
  table.flush();
  log.info("table: " + table.path());
  if (sweep.plots)
    draw_plot_logged({table.path(), out + "/" + name + ".png", sweep.parameters[param], plotted,
                      "Mean entanglement over " + sweep.parameters[param], sweep.parameters[param], "T_ave", false,
                      true},
                     log);
}

/// Each case that ran analysed into OUT/<case>, then the tables over each parameter.
int analyse_sweep(const AnalyzeRequest& r) {
  Sweep sweep = read_sweep(r.run_dir);
  const std::vector<double> strains = r.strains.empty() ? std::vector<double>{0.0} : r.strains;
  const std::string out = output_folder(r);
  ensure_directory(out);
  RunLog log(out + "/analysis.log");
  log.info("analysis of the sweep " + r.run_dir + ": " + std::to_string(sweep.cases.size()) + " cases");
  int analysed = 0;
  for (SweepCase& c : sweep.cases) {
    if (!c.ran) {
      log.warn(c.name + ": its run failed; left out");
      continue;
    }
    analyse_case(r.run_dir, strains, out, c, sweep.plots, log);
    analysed += std::any_of(c.at.begin(), c.at.end(), [](const auto& f) { return f.has_value(); });
  }
  if (analysed == 0) throw InputError("sweep " + r.run_dir + ": no case that ran has a state at the strains asked for");
  for (std::size_t p = 0; p < sweep.parameters.size(); ++p) write_over_parameter(out, sweep, p, strains, log);
  return 0;
}

}  // namespace

int run_analysis(const AnalyzeRequest& request) {
  if (fs::exists(request.run_dir + "/" + kSweepSummaryFile)) return analyse_sweep(request);
  return analyse_single_run(request);
}

}  // namespace tangle
