#include "cli/sweep.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <map>
#include <sstream>

#include "protocols/protocol.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "src/io/plot.hpp"
#include "src/io/process.hpp"
#include "src/io/run_log.hpp"

namespace tangle {
namespace {

struct Param {
  std::string name;    ///< as given (theta, mu, rate or a key)
  std::string key;     ///< the scene key it sets
  std::vector<std::string> values;
};

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

/// A parameter NAME=v1,v2,...: NAME is a scene key, mu (contact.friction) or one of the protocol's aliases.
Param parse_param(const std::string& text, const SceneSpec& scene) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError("--param: '" + text + "' is not NAME=v1,v2,... (e.g. --param theta=40,60,90)");
  Param p;
  p.name = text.substr(0, eq);
  p.values = split(text.substr(eq + 1), ',');
  for (const std::string& v : p.values)
    if (v.empty()) throw InputError("--param: '" + text + "' has an empty value");
  std::vector<std::pair<std::string, std::string>> aliases = protocol_of(scene).sweep_aliases(scene);
  aliases.push_back({"mu", "contact.friction"});
  p.key = p.name;
  for (const auto& [alias, key] : aliases)
    if (alias == p.name) p.key = key;
  if (p.key == p.name && p.name.find('.') == std::string::npos) {
    std::string known;
    for (const auto& [alias, key] : aliases) known += (known.empty() ? "" : ", ") + alias;
    throw InputError("--param " + p.name + ": not a scene key, nor an alias of this scene (" + known + ")");
  }
  return p;
}

/// The single data row of a one-row CSV (header -> cell); empty when missing.
std::map<std::string, std::string> read_summary(const std::string& path) {
  std::map<std::string, std::string> out;
  try {
    const CsvRows csv = read_csv(path);
    if (csv.rows.empty()) return out;
    for (std::size_t k = 0; k < csv.columns.size() && k < csv.rows[0].size(); ++k) out[csv.columns[k]] = csv.rows[0][k];
  } catch (const InvariantError&) {
    // no summary: the case failed before writing it
  }
  return out;
}

struct Case {
  std::vector<std::string> values;  ///< one per parameter
  std::vector<std::string> sets;    ///< all overrides for this case
  std::string dir;
  int exit_code = -1;
};

pid_t launch(const SweepRequest& r, const Case& c) {
  std::vector<std::string> args = {r.executable, "run", r.scene_file, "--clean", "--out", c.dir};
  for (const std::string& s : c.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return start_process(args, c.dir + "/console.log");
}

}  // namespace

int run_sweep(const SweepRequest& r) {
  if (r.jobs < 1) throw InputError("--jobs " + std::to_string(r.jobs) + ": must be at least 1");
  if (r.params.empty()) throw InputError("sweep: give at least one --param NAME=v1,v2,...");
  const SceneSpec base = load_scene_file(r.scene_file, r.sets);
  std::vector<Param> params;
  for (const std::string& text : r.params) params.push_back(parse_param(text, base));

  // The cartesian product, first parameter varying slowest; every case validated up front.
  std::vector<Case> cases(1);
  for (const Param& p : params) {
    std::vector<Case> next;
    for (const Case& c : cases)
      for (const std::string& v : p.values) {
        Case d = c;
        d.values.push_back(v);
        d.sets.push_back(p.key + "=" + v);
        next.push_back(d);
      }
    cases = std::move(next);
  }
  ensure_directory(r.out_dir);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    std::vector<std::string> sets = r.sets;
    sets.insert(sets.end(), cases[k].sets.begin(), cases[k].sets.end());
    load_scene_file(r.scene_file, sets);  // throws InputError naming the bad value
    cases[k].sets = sets;
    cases[k].dir = r.out_dir + "/case_" + std::to_string(k);
    ensure_directory(cases[k].dir);
  }

  RunLog log(r.out_dir + "/sweep.log");
  log.info("sweep of " + r.scene_file + ": " + std::to_string(cases.size()) + " combinations, " +
           std::to_string(r.jobs) + " at a time");
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  Progress progress(log, "sweep", double(cases.size()), 0.0);
  while (done < cases.size()) {
    while (running.size() < static_cast<std::size_t>(r.jobs) && next < cases.size()) {
      running[launch(r, cases[next])] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = wait(&status);
    if (pid < 0) throw InvariantError("sweep: lost track of the running combinations");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Case& c = cases[it->second];
    c.exit_code = exit_code_of(status);
    running.erase(it);
    ++done;
    std::string label;
    for (std::size_t p = 0; p < params.size(); ++p) label += (p ? " " : "") + params[p].name + "=" + c.values[p];
    log.info("  " + label + ": " + (c.exit_code == 0 ? "ok" : "FAILED (exit " + std::to_string(c.exit_code) +
                                                                 ", see " + c.dir + "/console.log)"));
    progress.update(double(done));
  }

  // Summary: parameters, status and the protocol's figures of each case.
  const SweepSummary read = protocol_of(base).sweep_summary();
  const std::vector<std::string>& figures = read.figures;
  std::vector<std::string> columns;
  for (const Param& p : params) columns.push_back(p.name);
  columns.push_back("status");
  columns.insert(columns.end(), figures.begin(), figures.end());
  CsvTable summary(r.out_dir + "/sweep_summary.csv", columns);
  int failed = 0;
  for (const Case& c : cases) {
    std::vector<std::string> row = c.values;
    row.push_back(c.exit_code == 0 ? "ok" : "failed (exit " + std::to_string(c.exit_code) + ")");
    const auto figs = c.exit_code == 0 && !read.file.empty() ? read_summary(c.dir + "/" + read.file)
                                                             : std::map<std::string, std::string>{};
    for (const std::string& f : figures) row.push_back(figs.count(f) ? figs.at(f) : "");
    summary.add_text_row(row);
    failed += c.exit_code != 0;
  }
  summary.flush();

  if (!read.plotted.empty()) {
    // Pivot: the first parameter along x, one column per combination of the others.
    std::vector<std::string> x_values = params[0].values, series;
    std::map<std::pair<std::string, std::string>, std::string> cell;
    for (const Case& c : cases) {
      std::string name = read.plotted;
      for (std::size_t p = 1; p < params.size(); ++p) name += " " + params[p].name + "=" + c.values[p];
      if (std::find(series.begin(), series.end(), name) == series.end()) series.push_back(name);
      const auto figs =
          c.exit_code == 0 ? read_summary(c.dir + "/" + read.file) : std::map<std::string, std::string>{};
      cell[{c.values[0], name}] = figs.count(read.plotted) ? figs.at(read.plotted) : "";
    }
    std::vector<std::string> pivot_columns = {params[0].name};
    pivot_columns.insert(pivot_columns.end(), series.begin(), series.end());
    CsvTable pivot(r.out_dir + "/sweep_strength.csv", pivot_columns);
    for (const std::string& x : x_values) {
      std::vector<std::string> row = {x};
      for (const std::string& s : series) row.push_back(cell[{x, s}]);
      pivot.add_text_row(row);
    }
    pivot.flush();
    if (base.output.plots) {
      PlotRequest plot{pivot.path(), r.out_dir + "/sweep_strength.png", params[0].name, series,
                       "Strength", params[0].name, read.plotted_label, true};
      const std::string problem = draw_plot(plot);
      if (problem.empty()) log.info("plot: " + plot.png_path);
      else log.warn("plot not drawn: " + problem);
    }
  }
  log.info(std::to_string(cases.size() - failed) + " of " + std::to_string(cases.size()) +
           " combinations succeeded; summary in " + summary.path());
  return failed == 0 ? 0 : 1;
}

}  // namespace tangle
