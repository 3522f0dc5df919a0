// The clamped-rod benchmarks of validation/analytic_benchmarks.hpp: the tip deflection of a
// bonded circular rod against continuum Timoshenko (the discretisation deficit) and against the
// bonded-rod formula (exact), at two spacings. The rigidities of both references come from the
// closed forms of the circle; test_section_stiffness.cpp checks both section axes, the axial and
// the torsional compliance against closed forms of its own.
#include <gtest/gtest.h>

#include "tests/validation/expect_benchmark.hpp"
#include "validation/analytic_benchmarks.hpp"

namespace tangle::test {
namespace {

TEST(Cantilever, TipDeflectionTimoshenkoAtSpacingD) {
  expect_within_tolerance(validation::cantilever_vs_timoshenko(1.0));
  expect_within_tolerance(validation::cantilever_vs_bonded_rod(1.0));
}
TEST(Cantilever, TipDeflectionTimoshenkoAtSpacingQuarterD) {
  expect_within_tolerance(validation::cantilever_vs_timoshenko(0.25));
  expect_within_tolerance(validation::cantilever_vs_bonded_rod(0.25));
}

}  // namespace
}  // namespace tangle::test
