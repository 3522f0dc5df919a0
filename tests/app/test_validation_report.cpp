// The pieces of `tangle validate`: the report and its checks, the curve error of a run against
// a reference, and child processes with a time limit.
#include <gtest/gtest.h>

#include <cmath>

#include "src/io/process.hpp"
#include "validation/pair_runs.hpp"
#include "validation/report.hpp"

namespace tangle::validation {
namespace {

TEST(ValidateReport, ChecksAreCountedAndFailuresListedFirst) {
  Report r("/tmp");
  r.heading(2, "Section");
  r.table({"a", "b|c"}, {{"1", "x|y"}});
  EXPECT_TRUE(r.check(true, "first holds"));
  EXPECT_FALSE(r.check(false, "second fails"));
  EXPECT_EQ(r.checks(), 2);
  EXPECT_EQ(r.failed_checks(), 1);
  const std::string md = r.markdown("Title", "preamble");
  EXPECT_NE(md.find("**Checks: 1 of 2 passed.**"), std::string::npos) << md;
  EXPECT_LT(md.find("- second fails"), md.find("## Section"));  // failures summarised at the top
  EXPECT_NE(md.find("| b\\|c |"), std::string::npos) << md;     // cells cannot break the table
  EXPECT_NE(md.find("- **FAIL**: second fails"), std::string::npos);
}

PairRun curve(std::vector<double> u, std::vector<double> f) {
  PairRun r;
  r.outcome = Outcome::Converged;
  r.u_over_l = std::move(u);
  r.force = std::move(f);
  std::size_t peak = 0;
  for (std::size_t k = 0; k < r.force.size(); ++k)
    if (r.force[k] > r.force[peak]) peak = k;
  r.strength = r.force[peak];
  r.u_peak_over_l = r.u_over_l[peak];
  return r;
}

TEST(ValidateReport, CurveErrorInterpolatesTheRunAtTheReferenceSamplesUpToItsPeak) {
  // Reference F = 10 u on [0, 1] (peak at 1), then falling; the run F = 11 u sampled coarser.
  const PairRun ref = curve({0, 0.25, 0.5, 0.75, 1.0, 1.5}, {0, 2.5, 5, 7.5, 10, 0});
  const PairRun run = curve({0, 0.5, 1.0, 2.0}, {0, 5.5, 11, 0});
  // F_run - F_ref = u at the five samples up to the peak: RMS = sqrt(mean(u^2)) / 10.
  const double expected = std::sqrt((0 + 0.0625 + 0.25 + 0.5625 + 1.0) / 5) / 10;
  EXPECT_NEAR(rms_curve_error(run, ref), expected, 1e-12);
  EXPECT_NEAR(rms_curve_error(ref, ref), 0.0, 1e-15);
  // A run that stops before the reference peak has no curve error.
  EXPECT_TRUE(std::isnan(rms_curve_error(curve({0, 0.5}, {0, 5}), ref)));
  EXPECT_NEAR(relative_error(10.5, 10), 0.05, 1e-15);
}

TEST(ValidateProcess, ExitCodesAndTheTimeLimitAreReported) {
  const ProcessEnd ok = wait_process(start_process({"/bin/sh", "-c", "exit 3"}, "/dev/null"), 10);
  EXPECT_EQ(ok.exit_code, 3);
  EXPECT_FALSE(ok.timed_out);
  const ProcessEnd slow = wait_process(start_process({"/bin/sleep", "30"}, "/dev/null"), 0.2);
  EXPECT_TRUE(slow.timed_out);
  EXPECT_LT(slow.wall_seconds, 10);
  EXPECT_EQ(slow.exit_code, 128 + 9);  // SIGKILL
}

}  // namespace
}  // namespace tangle::validation
