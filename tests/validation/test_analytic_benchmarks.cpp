// The quick analytic benchmarks (validation/analytic_benchmarks.hpp), as the validation report
// lists them: every one within its tolerance, and the list covers the four benchmarks.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "src/core/errors.hpp"
#include "tests/validation/expect_benchmark.hpp"
#include "validation/analytic_benchmarks.hpp"

namespace tangle {
namespace {

bool any_named(const std::vector<validation::BenchmarkResult>& results, const std::string& part) {
  for (const auto& b : results)
    if (b.name.find(part) != std::string::npos) return true;
  return false;
}

TEST(ValidationAnalytic, QuickBenchmarksAreWithinTolerance) {
  const std::vector<validation::BenchmarkResult> results = validation::run_analytic_benchmarks(true);
  for (const auto& b : results) {
    std::printf("%-70s %-45s %.9g vs %.9g: error %.2e (tolerance %.1e), %.3g s\n", b.name.c_str(), b.quantity.c_str(),
                b.value, b.reference, b.error, b.tolerance, b.wall_seconds);
    test::expect_within_tolerance(b);
    EXPECT_GT(b.tolerance, 0) << b.name;
    EXPECT_FALSE(b.quantity.empty() || b.reference_doc.empty()) << b.name;
    EXPECT_GE(b.wall_seconds, 0) << b.name;
  }
  EXPECT_TRUE(any_named(results, "cantilever")) << "clamped rod under a tip load";
  EXPECT_TRUE(any_named(results, "Hertz pair")) << "Hertz pair";
  EXPECT_TRUE(any_named(results, "below the friction angle")) << "sliding threshold: stick";
  EXPECT_TRUE(any_named(results, "above the friction angle")) << "sliding threshold: slide";
  EXPECT_TRUE(any_named(results, "truss limit load")) << "shallow-arch limit load";
}

// Bad benchmark parameters are refused as input errors.
TEST(ValidationAnalytic, ParametersOutsideTheirRangeAreRefused) {
  EXPECT_THROW(validation::cantilever_vs_bonded_rod(0.3), InputError);  // 20 d / 0.3 d bonds
  EXPECT_THROW(validation::sticking_below_friction_angle(10), InputError);  // tan(alpha) / mu < 1/2
  EXPECT_THROW(validation::sliding_above_friction_angle(-1), InputError);
  EXPECT_THROW(validation::arch_limit_load(0.1, false), InputError);
  validation::RampOptions o;
  o.samples = 0;
  EXPECT_THROW(validation::run_ramp(o), InputError);
}

}  // namespace
}  // namespace tangle
