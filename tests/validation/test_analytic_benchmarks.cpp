// The quick analytic benchmarks (validation/analytic_benchmarks.hpp), as the validation report
// lists them: every one within its tolerance, and the list covers the four benchmarks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "src/core/errors.hpp"
#include "tests/validation/expect_benchmark.hpp"
#include "validation/analytic_benchmarks.hpp"
#include "validation/arch_study.hpp"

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

// The truss's reference with both member ends free to turn is the pin-jointed von Mises truss:
// members of axial stiffness k = E A / L0 (L0 = sqrt(a^2 + h^2)) at apex height y carry
// k (L - L0), L = sqrt(a^2 + y^2), so the drive's force is P = 2 k y (L0 / L - 1), whose maximum
// lies at L^3 = L0 a^2. Clamped, the members also bend and the limit load is higher.
TEST(ValidationAnalytic, PinnedTrussReferenceIsTheVonMisesClosedForm) {
  const validation::ArchOptions o;
  const double pi = 3.14159265358979323846, a = o.half_span, h = o.rise;
  const double L0 = std::hypot(a, h), k = o.young_modulus * pi * o.diameter * o.diameter / 4 / L0;
  const double L = std::cbrt(L0 * a * a), y = std::sqrt(L * L - a * a);
  const validation::ElasticaLimit pinned = validation::arch_elastica_limit(o, true);
  EXPECT_NEAR(pinned.limit_load / (2 * k * y * (L0 / L - 1)), 1.0, 1e-9);
  EXPECT_NEAR(pinned.w_at_limit / (h - y), 1.0, 1e-4);  // at a flat maximum: the root of the load's accuracy
  EXPECT_GT(validation::arch_elastica_limit(o).limit_load, 1.1 * pinned.limit_load);
}

// Bad benchmark parameters are refused as input errors.
TEST(ValidationAnalytic, ParametersOutsideTheirRangeAreRefused) {
  EXPECT_THROW(validation::cantilever_vs_bonded_rod(0.3), InputError);  // 20 d / 0.3 d bonds
  EXPECT_THROW(validation::sticking_below_friction_angle(10), InputError);  // tan(alpha) / mu < 1/2
  EXPECT_THROW(validation::sliding_above_friction_angle(-1), InputError);
  EXPECT_THROW(validation::arch_limit_load(0.1), InputError);
  validation::RampOptions o;
  o.samples = 0;
  EXPECT_THROW(validation::run_ramp(o), InputError);
}

}  // namespace
}  // namespace tangle
