#pragma once
// `tangle validate`: runs the studies of validation/ and writes OUT/report.md with its tables
// (CSV) and plots (PNG), the runs it made under OUT/runs, and OUT/validate.log.
#include <string>
#include <vector>

namespace tangle::validation {

struct ValidateRequest {
  bool quick = true;                 ///< the cheap cases (CI); false: the full studies
  std::vector<std::string> studies;  ///< names (study_names()); empty: all of them
  std::string out_dir = "out/validate";
  std::string executable;            ///< the tangle binary that runs each case
  double time_limit = 0;             ///< per run [s]; 0: 120 s quick, 900 s full
  int jobs = 1;                      ///< runs made at once (at most the number of cores, for fair wall times)
};

/// The studies in report order: error-time, mass, convergence, extreme, analytic.
std::vector<std::string> study_names();

/// Runs the requested studies and writes the report. Returns 0 when every check passed, 1
/// otherwise; throws InputError for an unknown study name.
int run_validation(const ValidateRequest& request);

}  // namespace tangle::validation
