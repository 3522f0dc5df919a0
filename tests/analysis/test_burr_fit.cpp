#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "src/analysis/burr_fit.hpp"

namespace tangle::analysis {
namespace {

const BurrParameters kTrue{1.1, 2.5, 1.3};

std::vector<double> burr_samples(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> x(n);
  for (double& v : x) v = burr_sample(u(rng), kTrue);
  return x;
}

TEST(Burr, ClosedFormsAgree) {
  // P(alpha) = 1 - 2^-k; the pdf is dP/dx; the inverse CDF inverts P.
  EXPECT_NEAR(burr_cdf(kTrue.alpha, kTrue), 1 - std::pow(2.0, -kTrue.k), 1e-15);
  EXPECT_EQ(burr_cdf(0, kTrue), 0.0);
  EXPECT_EQ(burr_cdf(-1, kTrue), 0.0);
  EXPECT_EQ(burr_pdf(-1, kTrue), 0.0);
  EXPECT_EQ(burr_sample(0, kTrue), 0.0);
  EXPECT_TRUE(std::isinf(burr_sample(1, kTrue)));
  for (double x : {0.05, 0.3, 1.0, 1.7, 4.0, 20.0}) {
    const double h = 1e-6 * x;
    const double slope = (burr_cdf(x + h, kTrue) - burr_cdf(x - h, kTrue)) / (2 * h);
    EXPECT_NEAR(burr_pdf(x, kTrue), slope, 1e-7 * std::max(1.0, slope)) << "x = " << x;
    EXPECT_NEAR(burr_sample(burr_cdf(x, kTrue), kTrue), x, 1e-9 * x) << "x = " << x;
  }
  // k = c = 1: the log-logistic P = x / (alpha + x).
  EXPECT_NEAR(burr_cdf(3, {2, 1, 1}), 0.6, 1e-15);
}

// Samples at the CDF's midpoints (i - 1/2)/n: the true parameters give zero residuals.
TEST(BurrFit, RecoversTheParametersOfExactQuantiles) {
  std::vector<double> x(10000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = burr_sample((i + 0.5) / x.size(), kTrue);
  const BurrFit fit = fit_burr(x);
  EXPECT_TRUE(fit.converged);
  EXPECT_NEAR(fit.parameters.alpha, kTrue.alpha, 1e-6);
  EXPECT_NEAR(fit.parameters.c, kTrue.c, 1e-6);
  EXPECT_NEAR(fit.parameters.k, kTrue.k, 1e-6);
  EXPECT_LT(fit.rms_residual, 1e-9);
}

// Random samples: the estimates scatter along the alpha-k ridge of the Burr family (several
// percent in alpha and k at this sample size), while the fitted CDF stays within the
// Dvoretzky-Kiefer-Wolfowitz band of the true one (0.02: exceeded with probability < 1e-3).
TEST(BurrFit, RecoversKnownParametersFromRandomSamples) {
  const std::vector<double> x = burr_samples(10000, 42);
  const BurrFit fit = fit_burr(x);
  EXPECT_TRUE(fit.converged);
  EXPECT_EQ(fit.samples_used, 10000);
  EXPECT_EQ(fit.samples_left_out, 0);
  EXPECT_NEAR(fit.parameters.alpha, kTrue.alpha, 0.10 * kTrue.alpha);
  EXPECT_NEAR(fit.parameters.c, kTrue.c, 0.05 * kTrue.c);
  EXPECT_NEAR(fit.parameters.k, kTrue.k, 0.15 * kTrue.k);
  for (double t = 0.01; t < 10; t += 0.01) EXPECT_NEAR(burr_cdf(t, fit.parameters), burr_cdf(t, kTrue), 0.02);
  for (double sd : {fit.deviation.alpha, fit.deviation.c, fit.deviation.k}) {
    EXPECT_GT(sd, 0);
    EXPECT_LT(sd, 0.01);
  }
  // A least-squares minimum: no worse than the true parameters on the same residuals.
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) sum += std::pow(burr_cdf(sorted[i], kTrue) - (i + 0.5) / 10000, 2);
  EXPECT_LE(fit.rms_residual, std::sqrt(sum / 10000));
  EXPECT_LT(fit.rms_residual, 0.01);
}

TEST(BurrFit, LeavesOutNonPositiveSamplesAndIsDeterministic) {
  std::vector<double> x = burr_samples(2000, 5);
  const BurrFit clean = fit_burr(x);
  x.insert(x.begin() + 100, {-1.0, 0.0, std::nan(""), INFINITY});
  const BurrFit fit = fit_burr(x);
  EXPECT_EQ(fit.samples_used, 2000);
  EXPECT_EQ(fit.samples_left_out, 4);
  EXPECT_EQ(fit.parameters.alpha, clean.parameters.alpha);
  EXPECT_EQ(fit.parameters.c, clean.parameters.c);
  EXPECT_EQ(fit.parameters.k, clean.parameters.k);
  EXPECT_EQ(fit.deviation.k, clean.deviation.k);
}

TEST(BurrFit, AnotherFamilyGivesAFiniteFit) {
  std::mt19937_64 rng(11);
  std::lognormal_distribution<double> lognormal(0.0, 0.8);
  std::vector<double> x(5000);
  for (double& v : x) v = lognormal(rng);
  const BurrFit fit = fit_burr(x);
  for (double v : {fit.parameters.alpha, fit.parameters.c, fit.parameters.k, fit.rms_residual}) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GT(v, 0);
  }
  EXPECT_LT(fit.rms_residual, 0.05);
}

TEST(BurrFit, TooFewSamplesGiveNoFit) {
  for (const std::vector<double>& x : {std::vector<double>{}, std::vector<double>{1, 2, -3, 0.5}}) {
    const BurrFit fit = fit_burr(x);
    EXPECT_FALSE(fit.converged);
    EXPECT_EQ(fit.samples_used + fit.samples_left_out, static_cast<int>(x.size()));
    EXPECT_TRUE(std::isnan(fit.parameters.alpha));
    EXPECT_TRUE(std::isnan(fit.rms_residual));
  }
}

}  // namespace
}  // namespace tangle::analysis
