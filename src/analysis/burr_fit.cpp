#include "src/analysis/burr_fit.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/errors.hpp"

namespace tangle::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// log(1 + e^z) without overflow for large z.
template <typename T>
T softplus(const T& z) {
  using std::exp;
  using std::log1p;
  return z > T(0.0) ? z + log1p(exp(-z)) : log1p(exp(z));
}

/// P(x) from log x and the log-parameters: 1 - exp(-k log(1 + (x/alpha)^c)).
template <typename T>
T cdf_of_log(double log_x, const T& log_alpha, const T& c, const T& k) {
  using std::expm1;
  return -expm1(-k * softplus(c * (log_x - log_alpha)));
}

void check_parameters(const BurrParameters& p) {
  TANGLE_CHECK(p.alpha > 0 && p.c > 0 && p.k > 0 && std::isfinite(p.alpha) && std::isfinite(p.c) && std::isfinite(p.k),
               "Burr parameters must be positive and finite");
}

/// Residuals P(x_(i)) - (i - 1/2)/n over the sorted log-samples; parameters (log alpha, log c, log k).
struct CdfResiduals {
  const std::vector<double>& log_x;

  template <typename T>
  bool operator()(const T* q, T* residual) const {
    using std::exp;
    const T c = exp(q[1]), k = exp(q[2]);
    const double n = static_cast<double>(log_x.size());
    for (std::size_t i = 0; i < log_x.size(); ++i) residual[i] = cdf_of_log(log_x[i], q[0], c, k) - (i + 0.5) / n;
    return true;
  }
};

double median_of_sorted(const std::vector<double>& x) {
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/// Standard deviations of (log alpha, log c, log k), scaled by the residual variance.
bool log_parameter_deviations(ceres::Problem& problem, double* q, double residual_variance, double* sd) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  options.num_threads = 1;
  ceres::Covariance covariance(options);
  if (!covariance.Compute(std::vector<const double*>{q}, &problem)) return false;
  double cov[9];
  if (!covariance.GetCovarianceBlock(q, q, cov)) return false;
  for (int a = 0; a < 3; ++a) sd[a] = std::sqrt(residual_variance * cov[4 * a]);
  return true;
}

}  // namespace

double burr_cdf(double x, const BurrParameters& p) {
  check_parameters(p);
  if (!(x > 0)) return 0;
  return cdf_of_log(std::log(x), std::log(p.alpha), p.c, p.k);
}

double burr_pdf(double x, const BurrParameters& p) {
  check_parameters(p);
  if (!(x > 0)) return 0;
  const double log_ratio = std::log(x / p.alpha);
  return std::exp(std::log(p.k * p.c / p.alpha) + (p.c - 1) * log_ratio - (p.k + 1) * softplus(p.c * log_ratio));
}

double burr_sample(double u, const BurrParameters& p) {
  check_parameters(p);
  TANGLE_CHECK(u >= 0 && u <= 1, "Burr sample: u must be in [0, 1]");
  // (1 - u)^(-1/k) - 1 = expm1(-log1p(-u) / k), accurate for small u.
  return p.alpha * std::pow(std::expm1(-std::log1p(-u) / p.k), 1 / p.c);
}

BurrFit fit_burr(const std::vector<double>& samples) {
  BurrFit fit;
  std::vector<double> x;
  for (double s : samples)
    if (s > 0 && std::isfinite(s)) x.push_back(s);
  fit.samples_used = static_cast<int>(x.size());
  fit.samples_left_out = static_cast<int>(samples.size() - x.size());
  if (x.size() < 4) {
    fit.parameters = fit.deviation = {kNaN, kNaN, kNaN};
    fit.rms_residual = kNaN;
    return fit;
  }
  std::sort(x.begin(), x.end());
  std::vector<double> log_x(x.size());
  std::transform(x.begin(), x.end(), log_x.begin(), [](double v) { return std::log(v); });

  double q[3] = {std::log(median_of_sorted(x)), std::log(2.0), 0.0};
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CdfResiduals, ceres::DYNAMIC, 3>(
                               new CdfResiduals{log_x}, static_cast<int>(log_x.size())),
                           nullptr, q);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  const double n = static_cast<double>(x.size());
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  fit.parameters = {std::exp(q[0]), std::exp(q[1]), std::exp(q[2])};
  fit.rms_residual = std::sqrt(2 * summary.final_cost / n);
  double sd[3];
  if (log_parameter_deviations(problem, q, 2 * summary.final_cost / (n - 3), sd))
    fit.deviation = {fit.parameters.alpha * sd[0], fit.parameters.c * sd[1], fit.parameters.k * sd[2]};
  else
    fit.deviation = {kNaN, kNaN, kNaN};
  return fit;
}

}  // namespace tangle::analysis
