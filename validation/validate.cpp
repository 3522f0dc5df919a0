#include "validation/validate.hpp"

#include <sys/utsname.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <functional>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "src/io/plot.hpp"
#include "src/io/run_log.hpp"
#include "validation/studies.hpp"

namespace tangle::validation {
namespace {

struct Study {
  std::string name;
  std::function<void(StudyContext&)> run;
};

const std::vector<Study>& studies() {
  static const std::vector<Study> table = {
      {"error-time", study_error_against_time}, {"mass", study_mass_independence},
      {"convergence", study_convergence},       {"extreme", study_extreme_cases},
      {"analytic", study_analytic_benchmarks},  {"paper", study_paper_figure},
      {"bundle", study_bundle_paths},
  };
  return table;
}

/// The machine the report was measured on: CPU model, cores, kernel.
std::string machine_description() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  int cores = 0;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) model = line.substr(line.find(':') + 2);
    if (line.rfind("processor", 0) == 0) ++cores;
  }
  utsname u{};
  uname(&u);
  return model + ", " + std::to_string(cores) + " logical cores, " + u.sysname + " " + u.release;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

}  // namespace

std::vector<std::string> pair_sets(double theta_deg, double mu, const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"shapes.staple.theta=" + format_number(theta_deg), "contact.friction=" + format_number(mu)};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

std::vector<std::string> quasistatic_sets(double theta_deg, double mu, const std::vector<std::string>& extra) {
  std::vector<std::string> sets = pair_sets(theta_deg, mu, extra);
  sets.push_back("solver.kind=\"quasistatic\"");
  return sets;
}

std::string run_cell(const PairRun& r) {
  if (r.converged()) return format("%.5g N", r.strength);
  return std::string(outcome_name(r.outcome)) + ": " + shortened(r.diagnosis, 160);
}

std::string acceptable_end(const PairRun& r) {
  if (!r.finite_outputs || r.diagnosis.find("non-finite") != std::string::npos) return "";
  if (r.converged()) return "converged";
  if ((r.outcome == Outcome::Stopped || r.outcome == Outcome::Refused) && !r.diagnosis.empty() &&
      r.diagnosis.rfind("no diagnosis", 0) != 0)
    return std::string(outcome_name(r.outcome)) + " with a diagnosis";
  return "";
}

void StudyContext::plot(const std::string& name, const std::vector<std::string>& columns,
                        const std::vector<std::vector<double>>& values, const std::string& title,
                        const std::string& x_label, const std::string& y_label, bool log_x, bool log_y, bool points) {
  TANGLE_CHECK(columns.size() == values.size() && columns.size() >= 2, "a plot needs x and y columns of values");
  if (planning) return;
  CsvTable table(report.out_dir() + "/" + name + ".csv", columns);
  for (std::size_t r = 0; r < values[0].size(); ++r) {
    std::vector<std::string> cells;
    for (const auto& column : values) cells.push_back(std::isfinite(column[r]) ? format_number(column[r]) : "");
    table.add_text_row(cells);
  }
  table.flush();
  PlotRequest request;
  request.csv_path = table.path();
  request.png_path = report.out_dir() + "/" + name + ".png";
  request.x_column = columns[0];
  request.y_columns.assign(columns.begin() + 1, columns.end());
  request.title = title;
  request.x_label = x_label;
  request.y_label = y_label;
  request.markers = true;
  request.points = points;
  request.log_x = log_x;
  request.log_y = log_y;
  const std::string problem = values[0].empty() ? "no converged runs to plot" : draw_plot(request);
  report.image(name + ".png", title, problem);
  report.paragraph("Data: [" + name + ".csv](" + name + ".csv)");
}

std::vector<std::string> study_names() {
  std::vector<std::string> names;
  for (const Study& s : studies()) names.push_back(s.name);
  return names;
}

int run_validation(const ValidateRequest& request) {
  std::vector<const Study*> chosen;
  for (const Study& s : studies())
    if (request.studies.empty() || std::count(request.studies.begin(), request.studies.end(), s.name))
      chosen.push_back(&s);
  for (const std::string& name : request.studies) {
    const auto names = study_names();
    if (!std::count(names.begin(), names.end(), name)) {
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
      throw InputError("--study '" + name + "': no such study (known: " + known + ")");
    }
  }
  TANGLE_CHECK(!request.executable.empty(), "validate needs the tangle executable to run its cases");
  if (request.time_limit < 0) throw InputError("--time-limit " + format_number(request.time_limit) + ": must be >= 0 [s]");
  const double limit = request.time_limit > 0 ? request.time_limit : (request.quick ? 120.0 : 900.0);

  ensure_directory(request.out_dir);
  RunLog log(request.out_dir + "/validate.log");
  const double start = wall_seconds();
  const std::string mode = request.quick ? "quick" : "full";
  log.info("tangle " TANGLE_VERSION " validate (" + mode + "): " + std::to_string(chosen.size()) + " studies, runs in " +
           request.out_dir + "/runs, time limit " + format_duration(limit) + " per run");
  Report report(request.out_dir);
  PairRunner runner(request.executable, request.out_dir, limit, request.jobs, log);
  StudyContext context{request.quick, runner, report, log};
  if (request.jobs > 1) {
    // The studies ask for their runs without looking at results first: a pass over them with a
    // scratch report collects the runs, which are then made in parallel.
    Report scratch(request.out_dir);
    StudyContext planning{request.quick, runner, scratch, log, true};
    runner.begin_plan();
    for (const Study* s : chosen) s->run(planning);
    runner.run_plan();
  }
  std::string names;
  for (const Study* s : chosen) names += (names.empty() ? "" : ", ") + s->name;
  const std::string title = "tangle validation report (" + mode + ")";
  auto preamble = [&](const std::string& status) {
    return "tangle " TANGLE_VERSION ", `tangle validate " + std::string(request.quick ? "--quick" : "--full") +
           "`, studies: " + names + ".\n\nMachine: " + machine_description() + ". Date: " + utc_now() + ". " + status +
           (request.jobs > 1 ? " Runs were made " + std::to_string(request.jobs) + " at a time (wall times are per run)."
                             : "") +
           " Every run's scene, console and outputs are under `runs/` (`runs/NNN/command.txt` reproduces it).";
  };
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    log.info("study " + chosen[k]->name + " (" + std::to_string(k + 1) + " of " + std::to_string(chosen.size()) +
             "), " + format_duration(wall_seconds() - start) + " so far");
    try {
      chosen[k]->run(context);
    } catch (const std::exception& e) {
      report.check(false, "study " + chosen[k]->name + " could not finish: " + e.what());
    }
    report.write(title, preamble("In progress: " + std::to_string(k + 1) + " of " + std::to_string(chosen.size()) +
                                 " studies done."));
  }
  const double wall = wall_seconds() - start;
  report.write(title, preamble(std::to_string(runner.runs()) + " pair-test runs, total wall time " +
                               format_duration(wall) + "."));
  log.info(std::to_string(report.checks() - report.failed_checks()) + " of " + std::to_string(report.checks()) +
           " checks passed in " + format_duration(wall) + "; report: " + request.out_dir + "/report.md");
  if (report.failed_checks() > 0) log.warn("failed checks:\n" + report.failures());
  return report.failed_checks() == 0 ? 0 : 1;
}

}  // namespace tangle::validation
