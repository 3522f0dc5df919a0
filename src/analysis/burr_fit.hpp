#pragma once
// Burr type XII distribution and its least-squares fit to an empirical CDF.
//
//   P(x) = 1 - (1 + (x/alpha)^c)^(-k),
//   p(x) = (k c / alpha) (x/alpha)^(c-1) / (1 + (x/alpha)^c)^(k+1),   x > 0, alpha, c, k > 0.
//
// The fit minimises sum_i (P(x_(i)) - (i - 1/2)/n)^2 over the sorted positive samples
// x_(1) <= ... <= x_(n), with Ceres, in the parameters (log alpha, log c, log k) so that they
// stay positive. It starts from alpha = the sample median, c = 2, k = 1 (P(median) = 1/2).
// Samples that are not positive and finite are left out and counted: the distribution has no
// mass there. The standard deviations are those of a least-squares regression: the
// covariance of the log-parameters from ceres::Covariance, scaled by the residual variance
// (sum of squares / (n - 3)) and propagated to the parameters (sd(e^q) = e^q sd(q)). The
// residuals of a CDF fit are correlated, so they are nominal, for comparing fits.
#include <vector>

namespace tangle::analysis {

struct BurrParameters {
  double alpha = 1, c = 1, k = 1;
};

/// P(x); 0 for x <= 0. The parameters must be positive and finite.
double burr_cdf(double x, const BurrParameters& p);
/// p(x); 0 for x <= 0.
double burr_pdf(double x, const BurrParameters& p);
/// The inverse CDF, x with P(x) = u, for u in [0, 1] (infinite at 1): inverse-CDF sampling.
double burr_sample(double u, const BurrParameters& p);

struct BurrFit {
  BurrParameters parameters;  ///< fitted alpha, c, k
  BurrParameters deviation;   ///< their standard deviations; NaN when the covariance is singular
  double rms_residual = 0;    ///< RMS of P(x_(i)) - (i - 1/2)/n at the fit
  int samples_used = 0;       ///< positive finite samples
  int samples_left_out = 0;   ///< the others
  bool converged = false;     ///< Ceres reported convergence
};

/// Fits P to the samples. With fewer than 4 usable samples there is no fit: converged is
/// false and the parameters, deviations and RMS are NaN.
BurrFit fit_burr(const std::vector<double>& samples);

}  // namespace tangle::analysis
