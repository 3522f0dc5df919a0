#include "cli/sweep.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "protocols/protocol.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "src/io/output_folder.hpp"
#include "src/io/plot.hpp"
#include "src/io/process.hpp"
#include "src/io/run_log.hpp"
#include "src/io/stop_request.hpp"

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

/// What became of a case: not run yet, ended (ok or failed), or stopped by a signal after its
/// checkpoint (run.cpp), to be resumed.
enum class Status { Pending, Ok, Failed, Interrupted };

const char* status_text(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::Failed: return "failed";
    case Status::Interrupted: return "interrupted";
    case Status::Pending: break;
  }
  return "pending";
}

Status status_of(const std::string& text) {
  for (Status s : {Status::Ok, Status::Failed, Status::Interrupted})
    if (text == status_text(s)) return s;
  return Status::Pending;
}

struct Case {
  std::vector<std::string> values;  ///< one per parameter
  std::vector<std::string> sets;    ///< all overrides for this case
  std::string dir;
  std::string resolved;             ///< the case's resolved scene, as its run writes it
  Status status = Status::Pending;
  int exit_code = -1;
  bool resumed = false;             ///< its run goes on from its checkpoint
  std::map<std::string, std::string> figures;  ///< the protocol's summary row (empty for a failed case)
};

pid_t launch(const SweepRequest& r, const Case& c) {
  std::vector<std::string> args = {r.executable, "run"};
  if (c.resumed) {
    args.insert(args.end(), {"--resume", c.dir});
  } else {
    args.insert(args.end(), {r.scene_file, "--clean", "--out", c.dir});
    for (const std::string& s : c.sets) {
      args.push_back("--set");
      args.push_back(s);
    }
  }
  // In its own process group: a Ctrl-C at the terminal reaches the sweep alone, which passes one
  // SIGTERM on to each running case (a second signal would end a case before its checkpoint).
  return start_process(args, c.dir + "/console.log", ProcessGroup::Own);
}

/// "NAME=VALUE" for each parameter, joined by `separator`.
std::string assignments(const std::vector<Param>& params, const std::vector<std::string>& values,
                        const char* separator) {
  std::string text;
  for (std::size_t p = 0; p < params.size(); ++p) text += (p ? separator : "") + params[p].name + "=" + values[p];
  return text;
}

/// A case's folder name from its parameters' values, e.g. "theta=40_seed=2", characters other
/// than letters, digits and "=._+-" replaced by "_": a later sweep over more values finds the
/// cases it shares with this one in their folders.
std::string folder_name(const std::vector<Param>& params, const std::vector<std::string>& values) {
  std::string name = assignments(params, values, "_");
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && std::string("=._+-").find(ch) == std::string::npos) ch = '_';
  return name;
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
  std::set<std::string> names;
  for (Case& c : cases) {
    std::vector<std::string> sets = r.sets;
    sets.insert(sets.end(), c.sets.begin(), c.sets.end());
    c.resolved = load_scene_file(r.scene_file, sets).resolved_toml;  // throws InputError naming the bad value
    c.sets = sets;
    std::string name = folder_name(params, c.values);
    for (int k = 2; names.count(name); ++k) name = folder_name(params, c.values) + "~" + std::to_string(k);
    names.insert(name);
    c.dir = r.out_dir + "/" + name;
  }
  return cases;
}

/// The sweep's own files in its folder (its log, tables and plots), which --clean removes.
bool is_sweep_output(const std::string& file_name) {
  return file_name == "sweep.log" || (file_name.rfind("sweep_", 0) == 0 && is_run_output(file_name));
}

/// Refuses a folder holding another sweep unless it is to be cleaned or resumed; cleaning
/// removes the sweep's own files (each case's run then cleans its folder).
void prepare_sweep_folder(const std::string& out, OutputFolder mode) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool has_sweep = fs::exists(fs::path(out) / "sweep.log", ec);
  if (mode == OutputFolder::Resume && !has_sweep)
    throw InputError("output folder " + out + ": holds no sweep to resume (no sweep.log)");
  if (mode == OutputFolder::Fresh && has_sweep)
    throw InputError("output folder " + out + ": holds another sweep; choose another --out, add --clean to run every "
                     "case again, or --resume to continue it");
  if (mode == OutputFolder::Clean && has_sweep) {
    std::vector<fs::path> old;
    for (const fs::directory_entry& e : fs::directory_iterator(out, ec))
      if (e.is_regular_file() && is_sweep_output(e.path().filename().string())) old.push_back(e.path());
    for (const fs::path& p : old) fs::remove(p, ec);
  }
  ensure_directory(out);
}

/// --resume: each case as the stopped sweep left it (its summary row, by folder name): an ended
/// one is kept with its figures, an interrupted one with a checkpoint goes on from it, the rest
/// run afresh. A folder whose run resolved another scene (the scene file, --set or a value
/// changed) is refused: its files would be mixed with this sweep's.
void take_up_cases(const SweepRequest& r, const std::string& summary_file, std::vector<Case>& cases) {
  namespace fs = std::filesystem;
  std::map<std::string, Status> before;
  try {
    const CsvRows csv = read_csv(r.out_dir + "/" + kSweepSummaryFile);
    const int status = csv.column("status"), folder = csv.column("folder");
    if (status >= 0 && folder >= 0)
      for (const auto& row : csv.rows) before[fs::path(row[folder]).filename().string()] = status_of(row[status]);
  } catch (const InvariantError&) {
    // no summary yet: every case starts again
  }
  for (Case& c : cases) {
    const std::string resolved_file = c.dir + "/scene.resolved.toml";
    if (!fs::exists(resolved_file)) continue;
    std::ifstream in(resolved_file);
    const std::string resolved((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (resolved != c.resolved)
      throw InputError("--resume: " + c.dir + " holds a run of another scene than this sweep's case (the scene file, "
                       "a --set or a value changed); choose another --out, or --clean to run every case again");
    const auto it = before.find(fs::path(c.dir).filename().string());
    const Status was = it == before.end() ? Status::Pending : it->second;
    if (was == Status::Ok && (summary_file.empty() || fs::exists(c.dir + "/" + summary_file))) {
      c.status = Status::Ok;
      c.exit_code = 0;
      if (!summary_file.empty()) c.figures = read_summary(c.dir + "/" + summary_file);
    } else if (was == Status::Failed) {
      c.status = Status::Failed;
      c.exit_code = 1;
    } else {
      c.resumed = fs::exists(c.dir + "/checkpoint.state") && fs::exists(c.dir + "/run.log");
    }
  }
}

std::string label_of(const std::vector<Param>& params, const Case& c) { return assignments(params, c.values, " "); }

/// Why a case failed: the error line of its console, shortened.
std::string failure_reason(const Case& c) {
  std::ifstream in(c.dir + "/console.log");
  std::string line, reason;
  while (std::getline(in, line))
    if (line.rfind("tangle: ", 0) == 0) reason = line.substr(8);
  return shortened(reason.empty() ? "exit " + std::to_string(c.exit_code) : reason, 200);
}

/// sweep_summary.csv: the parameters, status, folder and the protocol's figures of each case,
/// written again (atomically) each time a case ends, so that it always shows the sweep so far.
std::string write_summary(const std::string& out_dir, const std::vector<Param>& params,
                          const std::vector<std::string>& figures, const std::vector<Case>& cases) {
  std::vector<std::string> columns;
  for (const Param& p : params) columns.push_back(p.name);
  columns.insert(columns.end(), {"status", "folder", "reason"});
  columns.insert(columns.end(), figures.begin(), figures.end());
  CsvTable summary(out_dir + "/" + kSweepSummaryFile, columns);
  for (const Case& c : cases) {
    std::vector<std::string> row = c.values;
    row.insert(row.end(), {status_text(c.status), c.dir, c.status == Status::Failed ? failure_reason(c) : ""});
    for (const std::string& f : figures) row.push_back(c.figures.count(f) ? c.figures.at(f) : "");
    summary.add_text_row(row);
  }
  summary.flush();
  return summary.path();
}

/// Runs the pending cases, `jobs` processes at a time, and reads each one's summary row as it
/// ends. A stop signal is passed on to the running cases, which checkpoint; none is started
/// after it. Returns whether the sweep was stopped.
bool run_cases(const SweepRequest& r, const std::vector<Param>& params, const SweepSummary& read,
               std::vector<Case>& cases, RunLog& log) {
  const StopSignalScope catch_stop;
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0, to_run = 0;
  for (const Case& c : cases) to_run += c.status == Status::Pending;
  Progress progress(log, "sweep", double(to_run), 0.0);
  bool passed_on = false;
  while (true) {
    while (!stop_requested() && running.size() < static_cast<std::size_t>(r.jobs) && next < cases.size()) {
      Case& c = cases[next++];
      if (c.status != Status::Pending) continue;
      if (c.resumed) log.info("  " + label_of(params, c) + ": resumed from its checkpoint");
      running[launch(r, c)] = static_cast<std::size_t>(&c - cases.data());
    }
    if (running.empty()) break;
    if (stop_requested() && !passed_on) {
      log.info(format("stopped by signal %d: %zu running case%s passed the signal on, to write %s checkpoint%s",
                      stop_signal(), running.size(), running.size() == 1 ? "" : "s",
                      running.size() == 1 ? "its" : "their", running.size() == 1 ? "" : "s"));
      for (const auto& [pid, k] : running) kill(pid, SIGTERM);
      passed_on = true;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid < 0) throw InvariantError("sweep: lost track of the running combinations");
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Case& c = cases[it->second];
    running.erase(it);
    c.exit_code = exit_code_of(status);
    // A case the passed-on signal ended without a checkpoint (a protocol that writes none) runs
    // again on --resume, as one that checkpointed goes on.
    const bool stopped = c.exit_code == kExitInterrupted || (passed_on && c.exit_code == 128 + SIGTERM);
    c.status = c.exit_code == 0 ? Status::Ok : stopped ? Status::Interrupted : Status::Failed;
    if (c.status == Status::Ok && !read.file.empty()) c.figures = read_summary(c.dir + "/" + read.file);
    log.info("  " + label_of(params, c) + ": " +
             (c.status == Status::Ok            ? std::string("ok")
              : c.status == Status::Interrupted ? "interrupted, its checkpoint in " + c.dir
                                                : "FAILED (exit " + std::to_string(c.exit_code) + ", see " + c.dir +
                                                      "/console.log)"));
    write_summary(r.out_dir, params, read.figures, cases);
    progress.update(double(++done));
  }
  return stop_requested();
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
    cell[{c.values[0], name}] = c.status == Status::Failed       ? kFailedCell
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
    for (const Case* c : group) ok += c->status == Status::Ok;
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
  const bool resume = r.folder == OutputFolder::Resume;
  prepare_sweep_folder(r.out_dir, r.folder);
  const SweepSummary read = protocol_of(base).sweep_summary();
  if (resume) take_up_cases(r, read.file, cases);
  for (const Case& c : cases) ensure_directory(c.dir);

  RunLog log(r.out_dir + "/sweep.log", true, resume);
  const int threads = share_threads_among(r.jobs);
  std::size_t kept = 0;
  for (const Case& c : cases) kept += c.status != Status::Pending;
  log.info(std::string(resume ? "sweep resumed, " : "sweep ") + "of " + r.scene_file + ": " +
           std::to_string(cases.size()) + " combinations" +
           (resume ? " (" + std::to_string(kept) + " ended before, kept)" : std::string()) + ", " +
           std::to_string(r.jobs) + " at a time, each on " + std::to_string(threads) + " thread" +
           (threads == 1 ? "" : "s"));
  write_summary(r.out_dir, params, read.figures, cases);
  const bool stopped = run_cases(r, params, read, cases, log);
  const std::string summary = write_summary(r.out_dir, params, read.figures, cases);
  if (!read.plotted.empty()) {
    write_pivot(r.out_dir, params, read, cases, base.output.plots, log);
    write_seed_statistics(r.out_dir, params, read, cases, base.output.plots, log);
  }
  std::size_t ok = 0, failed = 0;
  for (const Case& c : cases) ok += c.status == Status::Ok, failed += c.status == Status::Failed;
  if (stopped) {
    log.info(format("stopped: %zu of %zu combinations ended ok, %zu failed; summary so far in %s; continue with the "
                    "same command and --resume",
                    ok, cases.size(), failed, summary.c_str()));
    return kExitInterrupted;
  }
  log.info(std::to_string(ok) + " of " + std::to_string(cases.size()) + " combinations succeeded; summary in " + summary);
  return failed == 0 ? 0 : 1;
}

}  // namespace tangle
