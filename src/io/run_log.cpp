#include "src/io/run_log.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "src/core/errors.hpp"

namespace tangle {

double wall_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

std::string format_duration(double seconds) {
  char buf[32];
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) std::snprintf(buf, sizeof buf, "%.1fs", seconds);
  else if (seconds < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(seconds) / 60, int(seconds) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(seconds) / 3600, (int(seconds) % 3600) / 60);
  return buf;
}

RunLog::RunLog(const std::string& path, bool echo, bool append) : echo_(echo) {
  if (!path.empty()) {
    file_.open(path, append ? std::ios::app : std::ios::trunc);
    if (!file_) throw InputError("cannot write the run log '" + path + "'");
  }
}

void RunLog::info(const std::string& line) {
  if (file_.is_open()) file_ << line << std::endl;
  if (echo_) std::cerr << line << std::endl;
}

void RunLog::warn(const std::string& line) { info("warning: " + line); }

void RunLog::status(const std::string& line, bool record) {
  if (record && file_.is_open()) file_ << line << std::endl;
  if (echo_) std::cerr << line << std::endl;
}

Progress::Progress(RunLog& log, std::string label, double total, double interval_s, Total kind,
                   double record_interval_s)
    : log_(log),
      label_(std::move(label)),
      total_(total),
      interval_(interval_s),
      kind_(kind),
      record_interval_(record_interval_s),
      start_(wall_seconds()) {}

double Progress::elapsed() const { return wall_seconds() - start_; }

void Progress::update(double done, const std::string& detail) {
  const double now = wall_seconds();
  if (std::isnan(first_done_)) first_done_ = done;
  const bool finished = done >= total_;
  if (now - last_print_ < interval_ && !finished) return;
  last_print_ = now;
  const bool record = finished || now - last_record_ >= record_interval_;
  if (record) last_record_ = now;
  const double fraction = total_ > 0 ? std::min(1.0, done / total_) : 1.0;
  const double spent = now - start_;
  const double rate = (done - first_done_) / spent;
  const double eta = rate > 0 ? std::max(0.0, total_ - done) / rate : NAN;
  char buf[112];
  std::snprintf(buf, sizeof buf, "%5.1f%%  elapsed %s  ETA %s%s", 100 * fraction, format_duration(spent).c_str(),
                kind_ == Total::UpperBound ? "<= " : "", format_duration(eta).c_str());
  log_.status(label_ + ": " + buf + (detail.empty() ? "" : "  " + detail), record);
}

}  // namespace tangle
