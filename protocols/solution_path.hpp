#pragma once
// What a protocol needs of a solution path (docs/design.md §8.2): advance to the next row of
// its series (explicit: the steps that move the load parameter by one sample; quasi-static: one
// load increment), and read the state there, whichever path made it. The quasi-static path
// also writes increments.csv (one row per increment) and the contacts at the peak.
#include <memory>
#include <string>
#include <vector>

#include "models/model.hpp"

namespace tangle {

struct RunSetup;

/// A solution path as a protocol drives it.
class SolutionPath {
 public:
  virtual ~SolutionPath() = default;
  /// Moves on to the next row of the series; returns the load parameter lambda there [m].
  virtual double advance() = 0;
  virtual Vec3 reaction(const std::string& group) const = 0;
  virtual const std::vector<Vec3>& forces() const = 0;
  virtual double max_overlap() const = 0;
  /// Label of a VTK snapshot (simulated time, or lambda on the quasi-static path).
  virtual double snapshot_time() const = 0;
  /// Path-specific columns of the force series and the summary, and their values now.
  virtual std::vector<std::string> series_columns() const = 0;
  virtual std::vector<double> series_values() const = 0;
  virtual std::vector<std::string> summary_columns() const = 0;
  virtual std::vector<double> summary_values() const = 0;
  virtual std::string start_text() const = 0;
  virtual std::string end_text() const = 0;
  /// Called after each row (the row is the peak so far when `at_peak`) and at the end, also on failure.
  virtual void after_row(bool /*at_peak*/) {}
  virtual void flush() {}
};

/// The path of the run: explicit (advancing the load parameter by `sample` [m] per row) or
/// quasi-static (one increment per row).
std::unique_ptr<SolutionPath> make_solution_path(RunSetup& run, double sample);

}  // namespace tangle
