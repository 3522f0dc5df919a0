#include "cli/sweep.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "protocols/protocol.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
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
  std::map<std::string, std::string> figures;  ///< the protocol's summary row (empty for a failed case)
};

pid_t launch(const SweepRequest& r, const Case& c) {
  std::vector<std::string> args = {r.executable, "run", r.scene_file, "--clean", "--out", c.dir};
  for (const std::string& s : c.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return start_process(args, c.dir + "/console.log");
}

/// The cartesian product of the parameters' values, first parameter varying slowest; every
/// case's scene is loaded up front, so a bad value is refused before anything runs.
std::vector<Case> make_cases(const SweepRequest& r, const std::vector<Param>& params) {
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
  return cases;
}

std::string label_of(const std::vector<Param>& params, const Case& c) {
  std::string label;
  for (std::size_t p = 0; p < params.size(); ++p) label += (p ? " " : "") + params[p].name + "=" + c.values[p];
  return label;
}

/// Runs the cases, `jobs` processes at a time, and reads each one's summary row.
void run_cases(const SweepRequest& r, const std::vector<Param>& params, const std::string& summary_file,
               std::vector<Case>& cases, RunLog& log) {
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
    if (c.exit_code == 0 && !summary_file.empty()) c.figures = read_summary(c.dir + "/" + summary_file);
    running.erase(it);
    ++done;
    log.info("  " + label_of(params, c) + ": " +
             (c.exit_code == 0 ? "ok" : "FAILED (exit " + std::to_string(c.exit_code) + ", see " + c.dir + "/console.log)"));
    progress.update(double(done));
  }
}

/// Why a case failed: the error line of its console, shortened.
std::string failure_reason(const Case& c) {
  std::ifstream in(c.dir + "/console.log");
  std::string line, reason;
  while (std::getline(in, line))
    if (line.rfind("tangle: ", 0) == 0) reason = line.substr(8);
  return shortened(reason.empty() ? "exit " + std::to_string(c.exit_code) : reason, 200);
}

/// sweep_summary.csv: the parameters, status, folder and the protocol's figures of each case.
std::string write_summary(const std::string& out_dir, const std::vector<Param>& params,
                          const std::vector<std::string>& figures, const std::vector<Case>& cases) {
  std::vector<std::string> columns;
  for (const Param& p : params) columns.push_back(p.name);
  columns.insert(columns.end(), {"status", "folder", "reason"});
  columns.insert(columns.end(), figures.begin(), figures.end());
  CsvTable summary(out_dir + "/" + kSweepSummaryFile, columns);
  for (const Case& c : cases) {
    std::vector<std::string> row = c.values;
    row.insert(row.end(), {c.exit_code == 0 ? "ok" : "failed", c.dir, c.exit_code == 0 ? "" : failure_reason(c)});
    for (const std::string& f : figures) row.push_back(c.figures.count(f) ? c.figures.at(f) : "");
    summary.add_text_row(row);
  }
  summary.flush();
  return summary.path();
}

/// sweep_strength.csv and .png: the plotted figure, the first parameter along x, one column per
/// combination of the others; a failed case's cell reads "failed" (its reason is in the
/// summary) and the plot marks it on the x axis.
void write_pivot(const std::string& out_dir, const std::vector<Param>& params, const SweepSummary& read,
                 const std::vector<Case>& cases, bool plots, RunLog& log) {
  std::vector<std::string> series;
  std::map<std::pair<std::string, std::string>, std::string> cell;
  for (const Case& c : cases) {
    std::string name = read.plotted;
    for (std::size_t p = 1; p < params.size(); ++p) name += " " + params[p].name + "=" + c.values[p];
    if (std::find(series.begin(), series.end(), name) == series.end()) series.push_back(name);
    cell[{c.values[0], name}] = c.exit_code != 0              ? kFailedCell
                                : c.figures.count(read.plotted) ? c.figures.at(read.plotted)
                                                                : "";
  }
  std::vector<std::string> columns = {params[0].name};
  columns.insert(columns.end(), series.begin(), series.end());
  CsvTable pivot(out_dir + "/sweep_strength.csv", columns);
  for (const std::string& x : params[0].values) {
    std::vector<std::string> row = {x};
    for (const std::string& s : series) row.push_back(cell[{x, s}]);
    pivot.add_text_row(row);
  }
  pivot.flush();
  if (plots)
    draw_plot_logged({pivot.path(), out_dir + "/sweep_strength.png", params[0].name, series, "Strength",
                      params[0].name, read.plotted_label, true, false, false, false, kFailedCell},
                     log);
}

/// With a parameter named `seed`: sweep_over_seeds.csv and .png, the mean, standard deviation,
/// least and largest of each figure over the seeds that succeeded, for each combination of the
/// other parameters; the plotted figure's mean and spread against the first of them.
void write_seed_statistics(const std::string& out_dir, const std::vector<Param>& params, const SweepSummary& read,
                           const std::vector<Case>& cases, bool plots, RunLog& log) {
  std::size_t seed = params.size();
  for (std::size_t p = 0; p < params.size(); ++p)
    if (params[p].name == "seed") seed = p;
  if (seed == params.size() || params.size() < 2) return;
  std::vector<std::string> keys;  // the other parameters' values of each group, in case order
  std::map<std::string, std::vector<const Case*>> groups;
  for (const Case& c : cases) {
    std::string key;
    for (std::size_t p = 0; p < params.size(); ++p)
      if (p != seed) key += c.values[p] + "\x1f";
    if (!groups.count(key)) keys.push_back(key);
    groups[key].push_back(&c);
  }
  std::vector<std::string> columns;
  for (std::size_t p = 0; p < params.size(); ++p)
    if (p != seed) columns.push_back(params[p].name);
  columns.push_back("seeds_ok");
  for (const std::string& f : read.figures)
    for (const char* stat : {"_mean", "_sd", "_min", "_max"}) columns.push_back(f + stat);
  CsvTable table(out_dir + "/sweep_over_seeds.csv", columns);
  for (const std::string& key : keys) {
    const std::vector<const Case*>& group = groups[key];
    std::vector<std::string> row;
    for (std::size_t p = 0; p < params.size(); ++p)
      if (p != seed) row.push_back(group.front()->values[p]);
    int ok = 0;
    for (const Case* c : group) ok += c->exit_code == 0;
    row.push_back(std::to_string(ok));
    for (const std::string& f : read.figures) {
      std::vector<double> v;
      for (const Case* c : group)
        if (c->figures.count(f)) v.push_back(std::strtod(c->figures.at(f).c_str(), nullptr));
      if (v.empty()) {
        row.insert(row.end(), 4, "");
        continue;
      }
      double mean = 0, var = 0;
      for (double x : v) mean += x / v.size();
      for (double x : v) var += (x - mean) * (x - mean) / std::max<std::size_t>(1, v.size() - 1);
      for (double x : {mean, std::sqrt(var), *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())})
        row.push_back(format_number(x));
    }
    table.add_text_row(row);
  }
  table.flush();
  if (plots && seed != 0)
    draw_plot_logged({table.path(), out_dir + "/sweep_over_seeds.png", params[0].name,
                      {read.plotted + "_mean", read.plotted + "_min", read.plotted + "_max"},
                      "Mean and range over the seeds", params[0].name, read.plotted_label, true},
                     log);
}

}  // namespace

int run_sweep(const SweepRequest& r) {
  if (r.jobs < 1) throw InputError("--jobs " + std::to_string(r.jobs) + ": must be at least 1");
  if (r.params.empty()) throw InputError("sweep: give at least one --param NAME=v1,v2,...");
  const SceneSpec base = load_scene_file(r.scene_file, r.sets);
  std::vector<Param> params;
  for (const std::string& text : r.params) params.push_back(parse_param(text, base));
  std::vector<Case> cases = make_cases(r, params);

  RunLog log(r.out_dir + "/sweep.log");
  const int threads = share_threads_among(r.jobs);
  log.info("sweep of " + r.scene_file + ": " + std::to_string(cases.size()) + " combinations, " +
           std::to_string(r.jobs) + " at a time, each on " + std::to_string(threads) + " thread" +
           (threads == 1 ? "" : "s"));
  const SweepSummary read = protocol_of(base).sweep_summary();
  run_cases(r, params, read.file, cases, log);
  const std::string summary = write_summary(r.out_dir, params, read.figures, cases);
  if (!read.plotted.empty()) {
    write_pivot(r.out_dir, params, read, cases, base.output.plots, log);
    write_seed_statistics(r.out_dir, params, read, cases, base.output.plots, log);
  }
  int failed = 0;
  for (const Case& c : cases) failed += c.exit_code != 0;
  log.info(std::to_string(cases.size() - failed) + " of " + std::to_string(cases.size()) +
           " combinations succeeded; summary in " + summary);
  return failed == 0 ? 0 : 1;
}

}  // namespace tangle
