#pragma once
// The one assertion every analytic benchmark makes: its relative error within its tolerance.
#include <gtest/gtest.h>

#include <cmath>

#include "validation/analytic_benchmarks.hpp"

namespace tangle::test {

/// Expects a finite value and reference and error <= tolerance, naming the benchmark.
inline void expect_within_tolerance(const validation::BenchmarkResult& b) {
  EXPECT_TRUE(std::isfinite(b.value) && std::isfinite(b.reference) && std::isfinite(b.error)) << b.name;
  EXPECT_LE(b.error, b.tolerance) << b.name << ": " << b.quantity << " " << b.value << " against " << b.reference
                                  << " (" << b.reference_doc << ")";
}

}  // namespace tangle::test
