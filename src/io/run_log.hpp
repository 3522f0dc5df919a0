#pragma once
// The run log: every line goes to OUT/run.log (flushed per line, so it survives a failed
// run) and to standard error.
#include <cmath>
#include <fstream>
#include <string>

namespace tangle {

class RunLog {
 public:
  /// Opens path, truncated (or appended to: a resumed run); an empty path logs to standard
  /// error only.
  explicit RunLog(const std::string& path, bool echo = true, bool append = false);
  void info(const std::string& line);
  void warn(const std::string& line);
  /// A status line (progress): echoed; written to the file too when `record`.
  void status(const std::string& line, bool record = false);

 private:
  std::ofstream file_;
  bool echo_;
};

/// Progress with an estimated time to completion, printed at most every `interval_s` and
/// written to the run log's file at most every `record_interval_s` (and at the end). The rate
/// behind the estimate counts only the work done since the first update, so a run resumed
/// part-way does not take the earlier work as its own.
class Progress {
 public:
  /// What `total` is: the work the run does, or a cap it stops at unless it ends earlier (the
  /// pair test at B's release, the bundle at failure): the ETA is then an upper bound, shown
  /// as "ETA <= 3m05s".
  enum class Total { Expected, UpperBound };
  Progress(RunLog& log, std::string label, double total, double interval_s = 2.0, Total kind = Total::Expected,
           double record_interval_s = 60.0);
  /// Reports that `done` out of `total` units of work are finished.
  void update(double done, const std::string& detail = "");
  /// Elapsed wall time since construction [s].
  double elapsed() const;

 private:
  RunLog& log_;
  std::string label_;
  double total_;
  double interval_;
  Total kind_;
  double record_interval_;
  double start_;
  double first_done_ = NAN;
  double last_print_ = -1e30;
  double last_record_ = -1e30;
};

/// Wall-clock seconds from a monotonic clock.
double wall_seconds();
/// "1h02m", "3m05s", "12.3s".
std::string format_duration(double seconds);

}  // namespace tangle
