#pragma once
// The studies of `tangle validate`, each a section of the report with its checks. A quick
// study (CI, label validation) runs the cheap cases of the full one and asserts the same
// kind of tolerance.
#include <string>
#include <vector>

#include "src/io/run_log.hpp"
#include "validation/pair_runs.hpp"
#include "validation/report.hpp"

namespace tangle::validation {

struct StudyContext {
  bool quick;          ///< the cheap cases only
  PairRunner& runner;  ///< pair-test runs, shared (cached) between studies
  Report& report;
  RunLog& log;
  bool planning = false;  ///< a pass that only collects the runs (PairRunner::begin_plan): no plots

  /// Writes columns (one vector per column, NaN = empty cell) to OUT/NAME.csv and plots the
  /// y columns against x into OUT/NAME.png, then places the plot in the report.
  void plot(const std::string& name, const std::vector<std::string>& columns,
            const std::vector<std::vector<double>>& values, const std::string& title, const std::string& x_label,
            const std::string& y_label, bool log_x, bool log_y, bool points);
};

/// The overrides of the default pair scene for theta [deg] and mu, plus `extra`.
std::vector<std::string> pair_sets(double theta_deg, double mu, const std::vector<std::string>& extra = {});
/// The same on the quasi-static path.
std::vector<std::string> quasistatic_sets(double theta_deg, double mu, const std::vector<std::string>& extra = {});
/// Why a run's end is acceptable, or empty when it is not: converged, or stopped (or refused)
/// with a named diagnosis, with finite outputs. A stop on a non-finite state is a NaN that
/// arose inside a solver: not acceptable either.
std::string acceptable_end(const PairRun& run);
/// A one-cell summary of a run for tables: "8.379 N" or "stopped: <diagnosis, shortened>".
std::string run_cell(const PairRun& run);

/// Section 1: error of the pair strength and of F(u) against wall time, explicit path over
/// pull rate, mass scaling and time step, quasi-static path over increment and tolerance.
void study_error_against_time(StudyContext& c);
/// Section 2: explicit peak force against the inertial number, toward the quasi-static value.
void study_mass_independence(StudyContext& c);
/// Section 3: convergence in sphere spacing, load increment, Newton tolerance and time step.
void study_convergence(StudyContext& c);
/// Section 4: stiff and extreme cases end converged or with a named diagnosis.
void study_extreme_cases(StudyContext& c);
/// Section 5: analytic benchmarks with their errors.
void study_analytic_benchmarks(StudyContext& c);
/// Section 6: the pair strength against theta of the reference study, on both paths, for the
/// paper's contacts, stiff contacts and stiff contacts with plastic elbows, against the experiment.
void study_paper_figure(StudyContext& c);
/// Section 7: the bundle pull of one small pile on the quasi-static path and on the explicit
/// path at falling rates and masses (full only).
void study_bundle_paths(StudyContext& c);

}  // namespace tangle::validation
