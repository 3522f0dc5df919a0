#include "validation/pair_runs.hpp"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "src/io/process.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "protocols/scene.hpp"
#include "src/scene/default_scene.hpp"

namespace tangle::validation {
namespace {

/// The lines a failed run's console ends with ("tangle: run failed: ...", "tangle: error: ...").
std::string console_diagnosis(const std::string& console_path) {
  std::ifstream in(console_path);
  std::string line, diagnosis;
  for (const std::string prefix : {"tangle: run failed: ", "tangle: error: "}) {
    in.clear();
    in.seekg(0);
    while (std::getline(in, line))
      if (line.rfind(prefix, 0) == 0) diagnosis += (diagnosis.empty() ? "" : " ") + line.substr(prefix.size());
    if (!diagnosis.empty()) return diagnosis;
  }
  return "no diagnosis in " + console_path;
}

/// True when no CSV file in dir holds a non-finite number (a cell reading nan or inf).
bool csv_files_finite(const std::string& dir) {
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    const CsvRows csv = read_csv(entry.path().string());
    for (const auto& row : csv.rows)
      for (std::string cell : row) {
        std::transform(cell.begin(), cell.end(), cell.begin(), [](unsigned char c) { return std::tolower(c); });
        const std::size_t sign = cell.find_first_not_of("+-");
        if (sign != std::string::npos && (cell.compare(sign, 3, "nan") == 0 || cell.compare(sign, 3, "inf") == 0))
          return false;
      }
  }
  return true;
}

/// Sum of a column of a CSV file (0 when absent).
double column_sum(const std::string& path, const std::string& column) {
  if (!std::filesystem::exists(path)) return 0;
  const CsvRows csv = read_csv(path);
  double sum = 0;
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    if (std::isfinite(csv.number(r, column))) sum += csv.number(r, column);
  return sum;
}

std::vector<std::string> with_quiet_outputs(std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"output.vtk=false", "output.plots=false", "output.snapshots=0"});
  return sets;
}

}  // namespace

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::Converged: return "converged";
    case Outcome::Stopped: return "stopped";
    case Outcome::Refused: return "refused";
    case Outcome::TimedOut: return "timed out";
    case Outcome::Crashed: return "crashed";
  }
  return "?";
}

double relative_error(double value, double reference) { return std::abs(value / reference - 1); }

double rms_curve_error(const PairRun& run, const PairRun& ref) {
  if (run.u_over_l.size() < 2 || ref.u_over_l.empty() || run.u_over_l.back() < ref.u_peak_over_l) return std::nan("");
  double sum = 0;
  int n = 0;
  std::size_t j = 1;
  for (std::size_t k = 0; k < ref.u_over_l.size() && ref.u_over_l[k] <= ref.u_peak_over_l; ++k) {
    const double u = ref.u_over_l[k];
    while (j + 1 < run.u_over_l.size() && run.u_over_l[j] < u) ++j;
    const double u0 = run.u_over_l[j - 1], u1 = run.u_over_l[j];
    const double t = u1 > u0 ? std::clamp((u - u0) / (u1 - u0), 0.0, 1.0) : 0.0;
    const double f = run.force[j - 1] + t * (run.force[j] - run.force[j - 1]);
    sum += (f - ref.force[k]) * (f - ref.force[k]);
    ++n;
  }
  return n ? std::sqrt(sum / n) / ref.strength : std::nan("");
}

PairRunner::PairRunner(std::string executable, std::string out_dir, double time_limit_s, int jobs, RunLog& log)
    : executable_(std::move(executable)), out_dir_(std::move(out_dir)), time_limit_(time_limit_s), jobs_(jobs), log_(log) {
  if (jobs_ < 1) throw InputError("--jobs " + std::to_string(jobs_) + ": must be at least 1");
  ensure_directory(out_dir_ + "/runs");
}

PairRunner::Staple PairRunner::staple(const std::vector<std::string>& sets) {
  const SceneSpec scene = load_scene_text(default_scene_text(), "<default>", with_quiet_outputs(sets));
  const BuiltScene built = build_scene(scene);
  double mass = 0;
  for (std::size_t i = 0; i < built.system.spheres.size(); ++i)
    if (built.system.spheres.particle[i] == 1) mass += built.system.spheres.mass[i];
  return {mass * scene.table("solver")->number("mass_scale"),
          scene.shapes.at(scene.table("pair_test")->text("shape")).sphere_diameter};
}

PairRun& PairRunner::add(const std::string& key, const std::vector<std::string>& sets) {
  auto r = std::make_unique<PairRun>();
  char name[16];
  std::snprintf(name, sizeof name, "%03d", static_cast<int>(cache_.size()));
  r->dir = out_dir_ + "/runs/" + name;
  r->sets = sets;
  r->command = "tangle run";
  for (const std::string& s : with_quiet_outputs(sets)) r->command += " --set " + s;
  ensure_directory(r->dir);
  write_file_atomically(r->dir + "/command.txt", r->command + "\n");
  return *cache_.emplace(key, std::move(r)).first->second;
}

RunningProcess PairRunner::start(const PairRun& r) const {
  std::vector<std::string> args = {executable_, "run", "--clean", "--out", r.dir};
  for (const std::string& s : with_quiet_outputs(r.sets)) args.insert(args.end(), {"--set", s});
  RunningProcess p;
  p.start = wall_seconds();
  p.pid = start_process(args, r.dir + "/console.log");
  return p;
}

void PairRunner::finish(PairRun& r, const ProcessEnd& end) {
  r.wall_seconds = end.wall_seconds;
  if (end.timed_out) {
    r.outcome = Outcome::TimedOut;
    r.diagnosis = "no result within the time limit of " + format_duration(time_limit_);
  } else if (end.exit_code == 0) {
    r.outcome = Outcome::Converged;
  } else if (end.exit_code == 1 || end.exit_code == 2) {
    r.outcome = end.exit_code == 1 ? Outcome::Stopped : Outcome::Refused;
    r.diagnosis = console_diagnosis(r.dir + "/console.log");
  } else {
    r.outcome = Outcome::Crashed;
    r.diagnosis = "the process ended with exit code " + std::to_string(end.exit_code);
  }
  const std::string series_path = r.dir + "/pair_force.csv";
  if (std::filesystem::exists(series_path)) {
    const CsvRows series = read_csv(series_path);
    for (std::size_t k = 0; k < series.rows.size(); ++k) {
      r.u_over_l.push_back(series.number(k, "u_over_l"));
      r.force.push_back(series.number(k, "force_N"));
    }
  }
  r.finite_outputs = csv_files_finite(r.dir);
  if (r.converged()) {
    const CsvRows summary = read_csv(r.dir + "/pair_summary.csv");
    for (const std::string& c : summary.columns) r.summary[c] = summary.number(0, c);
    r.strength = r.summary.at("strength_N");
    r.u_peak_over_l = r.summary.at("u_at_peak_over_l");
    r.work = r.summary.count("steps") ? r.summary.at("steps") : r.summary.at("iterations");
  } else {
    r.work = column_sum(r.dir + "/increments.csv", "iterations");
  }
  log_.info("  " + r.dir + " (" + format_duration(r.wall_seconds) + "): " + outcome_name(r.outcome) +
            (r.converged() ? ", strength " + format_number(r.strength) + " N" : ": " + r.diagnosis) + "  [" +
            r.command + "]");
}

const PairRun& PairRunner::run(const std::vector<std::string>& sets) {
  // Runs are the same when their resolved scenes are; a scene refused as input is not run.
  std::string key, refusal;
  try {
    key = load_scene_text(default_scene_text(), "<default>", with_quiet_outputs(sets)).resolved_toml;
  } catch (const std::exception& e) {  // InputError; anything else would stop `tangle run` the same way
    key = "refused:" + std::string(e.what());
    for (const std::string& set : sets) key += " " + set;
    refusal = e.what();
  }
  auto found = cache_.find(key);
  if (found != cache_.end()) return *found->second;
  PairRun& r = add(key, sets);
  if (!refusal.empty()) {
    r.outcome = Outcome::Refused;
    r.diagnosis = refusal;
    log_.info("  " + r.dir + ": refused: " + refusal);
  } else if (planning_) {
    planned_.push_back(&r);
  } else {
    finish(r, wait_process(start(r).pid, time_limit_));
  }
  return r;
}

void PairRunner::run_plan() {
  planning_ = false;
  log_.info("running " + std::to_string(planned_.size()) + " pair tests, " + std::to_string(jobs_) + " at a time");
  Progress progress(log_, "runs", double(planned_.size()));
  std::vector<std::pair<PairRun*, RunningProcess>> running;
  std::size_t next = 0, done = 0;
  while (done < planned_.size()) {
    while (running.size() < static_cast<std::size_t>(jobs_) && next < planned_.size()) {
      running.emplace_back(planned_[next], start(*planned_[next]));
      ++next;
    }
    for (std::size_t k = 0; k < running.size();) {
      ProcessEnd end;
      if (!poll_process(running[k].second, time_limit_, end)) {
        ++k;
        continue;
      }
      finish(*running[k].first, end);
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      progress.update(double(++done));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  planned_.clear();
}

}  // namespace tangle::validation
