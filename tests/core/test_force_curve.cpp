#include <gtest/gtest.h>

#include <cmath>

#include "src/analysis/force_curve.hpp"

namespace tangle {
namespace {

// A sawtooth: rise to 1, drop to 0.4, rise to 2 (the maximum), drop to 0.
TEST(ForceCurve, FindsTheMaximumAndEverySnap) {
  std::vector<double> u, f;
  auto ramp = [&](double f0, double f1, int n) {
    for (int k = 0; k < n; ++k) {
      u.push_back(u.size() * 0.01);
      f.push_back(f0 + (f1 - f0) * k / double(n));
    }
  };
  ramp(0, 1, 50);
  ramp(1, 0.4, 3);
  ramp(0.4, 2, 60);
  ramp(2, 0, 4);
  u.push_back(u.size() * 0.01);
  f.push_back(0);
  const CurveSummary s = summarize_curve(u, f);
  EXPECT_NEAR(s.force_max, 2.0, 1e-12);
  ASSERT_EQ(s.snaps.size(), 2u);
  EXPECT_NEAR(s.snaps[0].force_peak, 1.0, 1e-12);
  EXPECT_NEAR(s.snaps[0].force_after, 0.4, 1e-12);
  EXPECT_NEAR(s.snaps[0].u_peak, 0.50, 1e-12);
  EXPECT_NEAR(s.snaps[1].u_peak, 1.13, 1e-12);
  EXPECT_NEAR(s.snaps[1].force_peak, s.force_max, 1e-12);
  EXPECT_NEAR(s.snaps[1].force_after, 0.0, 1e-12);
}

TEST(ForceCurve, SmallWigglesAreNotSnaps) {
  std::vector<double> u, f;
  for (int k = 0; k < 200; ++k) {
    u.push_back(k);
    f.push_back(1 + k * 0.01 + 0.02 * std::sin(k));  // at most a 4 % dip on a rising line
  }
  EXPECT_TRUE(summarize_curve(u, f).snaps.empty());
}

}  // namespace
}  // namespace tangle
