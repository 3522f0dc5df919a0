// NewtonMinimizer on analytic problems.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "solvers/newton_minimizer.hpp"
#include "src/core/errors.hpp"
#include "tests/solvers/analytic_problems.hpp"

namespace tangle {
namespace {

using namespace tangle::test;

/// Largest r_{k+1} / r_k^2 over the iterates with r_k <= r_max whose successor is above the
/// rounding floor: bounded for quadratic convergence.
double quadratic_rate_constant(const std::vector<double>& r, double r_max, double floor) {
  double c = 0.0;
  for (size_t k = 0; k + 1 < r.size(); ++k)
    if (r[k] <= r_max && r[k + 1] > floor) c = std::max(c, r[k + 1] / (r[k] * r[k]));
  return c;
}

/// Number of iterates with r_k <= r_max whose successor is above the floor (the steps the
/// rate test above actually looked at).
int rate_samples(const std::vector<double>& r, double r_max, double floor) {
  int n = 0;
  for (size_t k = 0; k + 1 < r.size(); ++k)
    if (r[k] <= r_max && r[k + 1] > floor) ++n;
  return n;
}

TEST(NewtonMinimizer, ConvexQuadraticInOneExactStep) {
  QuadraticProblem p(40);
  NewtonOptions o;
  o.rtol = 1e-12;
  o.regularization = 0.0;  // pure Newton: the regularisation eps M perturbs the first step
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.linear_solves, 2);  // the step, then the decrement test at the solution
  EXPECT_EQ(r.shifts, 0);
  EXPECT_EQ(r.steepest_descent_steps, 0);
  const Eigen::VectorXd x_star = Eigen::MatrixXd(p.A).ldlt().solve(p.b);
  EXPECT_LT((p.x - x_star).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LE(r.scaled_residual, 1e-12);
  EXPECT_NEAR(r.energy, -0.5 * p.b.dot(x_star), 1e-13);
  EXPECT_EQ(r.stability, Stability::Stable);
  ASSERT_EQ(r.residual_history.size(), 2u);
  // Symbolic analysis done once for both factorisations.
  EXPECT_EQ(newton.cholesky_stats().analyses, 1);
  EXPECT_EQ(newton.cholesky_stats().factorizations, 2);

  // With the default regularisation (eps = 1e-6 min(1, r) M) the first step is off by
  // O(1e-6) and a second one lands on the solution.
  QuadraticProblem q(40);
  NewtonOptions d;
  d.rtol = 1e-12;
  const SolveResult rd = NewtonMinimizer(d).solve(q);
  ASSERT_TRUE(rd.converged);
  EXPECT_EQ(rd.iterations, 2);
  EXPECT_LT((q.x - x_star).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(NewtonMinimizer, RosenbrockConvergesQuadraticallyToTheKnownMinimum) {
  RosenbrockProblem p;
  NewtonOptions o;
  o.rtol = 1e-12;
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_NEAR(p.x[0], 1.0, 1e-10);
  EXPECT_NEAR(p.x[1], 1.0, 1e-10);
  EXPECT_LT(r.iterations, 40);
  EXPECT_EQ(r.stability, Stability::Stable);
  // Quadratic rate near the minimum: r_{k+1} <= C r_k^2 with C of the order of
  // |E'| |H^-1|^2 / 2 = 2400 * 2.5^2 / 2 ~ 7.5e3 (H^-1 has norm ~2.5 at (1, 1)). A
  // linear rate would make r_{k+1} / r_k^2 blow up as r_k -> 0 (the samples reach r_k ~ 1e-6).
  EXPECT_GE(rate_samples(r.residual_history, 1e-1, 1e-13), 3);
  EXPECT_LT(quadratic_rate_constant(r.residual_history, 1e-1, 1e-13), 1e4);
}

TEST(NewtonMinimizer, IndefiniteStartIsShiftedAndStillReachesTheMinimum) {
  DoubleWellChain p(6);
  SpMat H0;
  p.hessian(H0);
  SparseCholesky probe;
  ASSERT_FALSE(probe.is_positive_definite(H0));  // the premise: indefinite at the start
  NewtonOptions o;
  o.rtol = 1e-12;
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_GT(r.shifts, 0);
  EXPECT_GT(newton.cholesky_stats().shifted_solves, 0);
  EXPECT_LT((p.x.array() - 1.0).abs().maxCoeff(), 1e-10);
  EXPECT_NEAR(r.energy, 0.0, 1e-20);
  EXPECT_EQ(r.stability, Stability::Stable);
}

// E = 1/2 |x|^2 whose steps are all taken on a projected Hessian 10 times too stiff (the
// exact one is reported indefinite): each step cuts the residual to 0.9 of itself, a crawl.
// With a stall window of 3 the solve stops after 3 steps, at 0.9^3 of the start; without one,
// and where the steps are cut by max_step, it crawls on to the iteration limit.
TEST(NewtonMinimizer, StallWindowStopsACrawlOnTheProjectedHessianOnly) {
  struct Crawl : VectorProblem {
    Crawl() : VectorProblem(VectorXd::Constant(3, 1.0)) {}
    double energy() override { return 0.5 * x.squaredNorm(); }
    void gradient(VectorXd& g) override { g = x; }
    void hessian(SpMat& H) override { H = dense_to_sparse(10.0 * Eigen::Matrix3d::Identity()); }
    void exact_hessian(SpMat& H) override { H = dense_to_sparse(-Eigen::Matrix3d::Identity()); }
  };
  NewtonOptions o;
  o.rtol = 1e-12;
  o.regularization = 0.0;
  o.check_stability = false;
  {
    Crawl p;
    const SolveResult r = NewtonMinimizer(o).solve(p, 40, 3);
    EXPECT_FALSE(r.converged);
    EXPECT_NE(r.reason.find("stalled"), std::string::npos) << r.reason;
    EXPECT_EQ(r.iterations, 3);
    EXPECT_NEAR(r.scaled_residual, std::pow(0.9, 3), 1e-12);
  }
  {
    Crawl p;
    const SolveResult r = NewtonMinimizer(o).solve(p, 40);
    EXPECT_EQ(r.iterations, 40) << "no window: the crawl goes on";
    EXPECT_NEAR(r.scaled_residual, std::pow(0.9, 40), 1e-12);
  }
  {
    Crawl p;
    NewtonOptions capped = o;
    capped.max_step = 0.05;  // the step 0.1 x is cut to 0.05: a walk, not a stall
    const SolveResult r = NewtonMinimizer(capped).solve(p, 10, 3);
    EXPECT_EQ(r.iterations, 10);
    EXPECT_EQ(r.reason, "maximum number of iterations reached");
  }
}

// E = E_0 + 1/2 x^T A x with E_0 = 1 and forces of 1e-6, stepped on a stiffer stand-in Hessian
// (I): the step lowers E by about 2.5e-12, far above its rounding (2e-14), while the largest
// force grows along it at every step length (A couples the largest component to the two
// others). The line search must take the step on the energy; a test of the residual alone
// would refuse every length.
TEST(NewtonMinimizer, AStepThatLowersTheEnergyAboveItsRoundingIsTakenThoughTheResidualGrows) {
  struct Coupled : VectorProblem {
    Coupled() : VectorProblem(VectorXd::Zero(3)) {
      A << 1, -0.6, -0.6, -0.6, 1, 0, -0.6, 0, 1;
      x = A.ldlt().solve(1e-6 * Eigen::Vector3d(1, 0.95, 0.95));
    }
    double energy() override { return 1.0 + 0.5 * x.dot(A * x); }
    void gradient(VectorXd& g) override { g = A * x; }
    void hessian(SpMat& H) override { H = dense_to_sparse(Eigen::Matrix3d::Identity()); }
    Eigen::Matrix3d A;
  };
  Coupled p;
  const Eigen::Vector3d g0 = p.A * p.x;
  const Eigen::Vector3d g1 = p.A * (p.x - g0);
  ASSERT_GT(g1.cwiseAbs().maxCoeff(), g0.cwiseAbs().maxCoeff()) << "the premise: the residual grows along the step";
  NewtonOptions o;
  o.rtol = 2e-7;
  o.hessian_strategy = HessianStrategy::Projected;
  o.check_stability = false;
  const SolveResult r = NewtonMinimizer(o).solve(p, 100);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_LE(r.scaled_residual, 2e-7);
  EXPECT_EQ(r.steepest_descent_steps, 0);
}

TEST(NewtonMinimizer, VonMisesTrussSnapsThroughAtTheClosedFormLimitLoad) {
  // Load-controlled sweep on the shallow truss: the apex follows the upper stable branch
  // up to the limit load and jumps to the inverted branch (y < -h) just beyond it.
  const double a = 1.0, h = 0.5, k = 100.0;
  VonMisesTruss t(a, h, k, 0.0);
  const double P_lim = t.limit_load();
  const double y_lim = t.limit_height();
  // Closed form, checked against the branch P(y) itself: a maximum at y_lim.
  EXPECT_GT(P_lim, t.load_at(y_lim * 0.99));
  EXPECT_GT(P_lim, t.load_at(y_lim * 1.01));
  NewtonOptions o;
  o.rtol = 1e-12;
  o.max_iterations = 200;
  NewtonMinimizer newton(o);
  for (double f : {0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 0.99}) {
    t.P = f * P_lim;
    const SolveResult r = newton.solve(t);
    ASSERT_TRUE(r.converged) << f << ": " << r.reason << ": " << r.diagnosis;
    EXPECT_EQ(r.stability, Stability::Stable);
    EXPECT_GT(t.x[1], y_lim) << "left the upper branch below the limit load, f = " << f;
    EXPECT_NEAR(t.load_at(t.x[1]), t.P, 1e-9 * P_lim);
    EXPECT_NEAR(t.x[0], 0.0, 1e-12);
  }
  EXPECT_EQ(newton.cholesky_stats().analyses, 1);  // symbolic analysis reused across solves
  t.P = 1.01 * P_lim;
  const SolveResult r = newton.solve(t);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_EQ(r.stability, Stability::Stable);
  EXPECT_LT(t.x[1], -h);  // snapped through to the inverted branch
  EXPECT_NEAR(t.load_at(t.x[1]), t.P, 1e-9 * P_lim);
}

TEST(NewtonMinimizer, VonMisesTrussDescendsFromNearTheSaddleToTheFarStableBranch) {
  const double a = 1.0, h = 0.5, k = 100.0;
  VonMisesTruss t(a, h, k, 0.0);
  t.P = 0.8 * t.limit_load();
  // The unstable equilibrium y2 in (0, y_lim): bisection on the branch.
  double lo = 1e-9, hi = t.limit_height();
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (t.load_at(mid) < t.P ? lo : hi) = mid;
  }
  const double y2 = 0.5 * (lo + hi);
  t.x << 0.0, y2 - 1e-3;  // just below the saddle: the energy decreases downwards
  NewtonOptions o;
  o.rtol = 1e-12;
  o.max_iterations = 200;
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(t);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_EQ(r.stability, Stability::Stable);
  EXPECT_LT(t.x[1], -h);
  EXPECT_NEAR(t.load_at(t.x[1]), t.P, 1e-9 * t.limit_load());
}

TEST(NewtonMinimizer, StopsWhenTheStateLeavesTheProblemsRegion) {
  // Past the limit load the truss snaps through to the inverted branch (y < -h); a region
  // |y - y_start| <= bound around the upper branch stops the minimiser on its way there, and a
  // region that holds the inverted branch lets it converge.
  struct BoundedTruss : VonMisesTruss {
    using VonMisesTruss::VonMisesTruss;
    double y_start = 0, bound = 0;
    bool left_region() const override { return std::abs(x[1] - y_start) > bound; }
  };
  const double a = 1.0, h = 0.5, k = 100.0;
  NewtonOptions o;
  o.rtol = 1e-12;
  o.max_iterations = 200;
  for (double bound : {0.1 * h, 4 * h}) {
    BoundedTruss t(a, h, k, 0.0);
    t.P = 1.01 * t.limit_load();
    t.y_start = t.x[1];
    t.bound = bound;
    const SolveResult r = NewtonMinimizer(o).solve(t);
    if (bound < h) {
      EXPECT_FALSE(r.converged);
      EXPECT_TRUE(r.left_region) << r.reason;
      EXPECT_GE(r.iterations, 1);
      EXPECT_GT(std::abs(t.x[1] - t.y_start), bound);  // stopped at the first step outside
      EXPECT_GT(t.x[1], -h);                          // short of the inverted branch
    } else {
      ASSERT_TRUE(r.converged) << r.reason;
      EXPECT_FALSE(r.left_region);
      EXPECT_LT(t.x[1], -h);
    }
  }
}

TEST(NewtonMinimizer, RigidBodyRotationWithTheExponentialRetraction) {
  const Eigen::Vector3d x_star(0.3, -0.2, 0.5);
  const Eigen::Matrix3d R_star = exp_so3(Eigen::Vector3d(0.9, -1.1, 0.6));  // 1.5 rad away
  RigidBodyProblem p = make_rigid_body(x_star, R_star);
  NewtonOptions o;
  o.rtol = 1e-12;
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_LT((p.x - x_star).norm(), 1e-10);
  EXPECT_LT((p.R - R_star).norm(), 1e-10);
  EXPECT_LT((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).norm(), 1e-13);  // still a rotation
  EXPECT_EQ(r.stability, Stability::Stable);
}

TEST(NewtonMinimizer, ReportsNonConvergenceWithTheDominantDofs) {
  const Eigen::Matrix3d R_star = exp_so3(Eigen::Vector3d(0.0, 0.0, 1.0));
  RigidBodyProblem p = make_rigid_body(Eigen::Vector3d(0.0, 0.0, 0.0), R_star);
  NewtonOptions o;
  o.max_iterations = 1;
  o.rtol = 1e-14;
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(p);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("maximum number of iterations"), std::string::npos);
  EXPECT_NE(r.diagnosis.find("largest at body "), std::string::npos) << r.diagnosis;
  EXPECT_EQ(r.stability, Stability::NotChecked);
  EXPECT_GT(r.residual, 0.0);
}

TEST(NewtonMinimizer, SpringNetworkConvergesQuadratically) {
  SpringNetwork p(4, 100.0, 10.0);
  NewtonOptions o;
  o.rtol = 1e-12;
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_EQ(r.stability, Stability::Stable);
  EXPECT_LE(r.scaled_residual, 1e-12);
  EXPECT_LT(r.iterations, 30);
  // The tip went down by a finite amount (the problem is really nonlinear).
  EXPECT_LT(p.x[p.dof(15) + 1] - 3.0, -0.3);
  EXPECT_GE(rate_samples(r.residual_history, 5e-2, 1e-13), 2);
  EXPECT_LT(quadratic_rate_constant(r.residual_history, 5e-2, 1e-13), 10.0);
  EXPECT_EQ(newton.cholesky_stats().analyses, 1);  // the pattern never changes

  // The projected Hessian alone (compressed springs' geometric terms clamped) converges
  // only linearly to the same minimum: this is why the exact Hessian is tried first.
  SpringNetwork q(4, 100.0, 10.0);
  o.hessian_strategy = HessianStrategy::Projected;
  const SolveResult rp = NewtonMinimizer(o).solve(q);
  ASSERT_TRUE(rp.converged) << rp.reason;
  EXPECT_GT(rp.iterations, 2 * r.iterations);
  EXPECT_LT((q.x - p.x).norm() / p.x.norm(), 1e-10);
}

TEST(NewtonMinimizer, ChordStepsReuseTheFactorisationOfAnEarlierNearbySolve) {
  // The spring network under a tip load stepped 10 -> 10.5 -> 40 N, once with chord steps and
  // once with a fresh factorisation at every iteration: the same minima, fewer factorisations.
  NewtonOptions fresh_options;
  fresh_options.rtol = 1e-11;
  NewtonOptions chord_options = fresh_options;
  chord_options.reuse_factorization = true;
  SpringNetwork fresh_net(4, 100.0, 10.0), chord_net(4, 100.0, 10.0);
  NewtonMinimizer fresh(fresh_options), chord(chord_options);
  for (double load : {10.0, 10.5, 40.0}) {
    fresh_net.f = chord_net.f = load;
    const int fresh_before = fresh.cholesky_stats().factorizations;
    const int chord_before = chord.cholesky_stats().factorizations;
    const SolveResult rf = fresh.solve(fresh_net);
    const SolveResult rc = chord.solve(chord_net);
    ASSERT_TRUE(rf.converged) << rf.reason;
    ASSERT_TRUE(rc.converged) << load << " N: " << rc.reason << ": " << rc.diagnosis;
    EXPECT_LE(rc.scaled_residual, 1e-11);
    EXPECT_LT((chord_net.x - fresh_net.x).cwiseAbs().maxCoeff(), 1e-9) << load << " N";
    EXPECT_EQ(rf.chord_steps, 0);
    const int fresh_count = fresh.cholesky_stats().factorizations - fresh_before;
    const int chord_count = chord.cholesky_stats().factorizations - chord_before;
    if (load == 10.5) {
      // Near the last minimum the kept factor takes every step.
      EXPECT_EQ(rc.chord_steps, rc.iterations);
      EXPECT_EQ(chord_count, 0);
      EXPECT_GT(fresh_count, 1);
    }
    if (load == 40.0) {
      // Four times the load: the kept factor falls short of chord_ratio and is renewed.
      EXPECT_GT(rc.chord_steps, 0);
      EXPECT_GE(chord_count, 1);
      EXPECT_LT(chord_count, fresh_count);
    }
  }
  // Forgotten, the factor is renewed before the first step.
  chord.forget_factorization();
  chord_net.f = 40.5;
  const int before = chord.cholesky_stats().factorizations;
  const SolveResult r = chord.solve(chord_net);
  ASSERT_TRUE(r.converged) << r.reason;
  EXPECT_GE(chord.cholesky_stats().factorizations - before, 1);
}

TEST(NewtonMinimizer, FloppyModeIsRegularisedWithoutShifts) {
  FloppyProblem p;
  NewtonOptions o;
  o.rtol = 1e-12;
  NewtonMinimizer newton(o);
  const SolveResult r = newton.solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_EQ(r.shifts, 0);  // eps M made the singular Hessian definite
  EXPECT_NEAR(p.x[0] + p.x[1], 1.0, 1e-12);
  EXPECT_NEAR(p.x[2], 0.0, 1e-12);
  // The floppy direction (1, -1) is not moved: the step stays in range(H).
  EXPECT_NEAR(p.x[0] - p.x[1], 0.3 - 2.0, 1e-6);
  EXPECT_LE(r.iterations, 3);
  // The exact Hessian is singular; within the stability tolerance it counts as stable.
  EXPECT_EQ(r.stability, Stability::Stable);
}

// E = -ln(2 - x) + (x - 3)^2 / 2 from x = -1: the first Newton step, (11/3) / (10/9) = 3.3, lands
// beyond the barrier x = 2, where E is not a number. The line search must reject that trial,
// backtrack, and never accept a non-finite energy on its way to the minimum (5 - sqrt 5) / 2.
TEST(NewtonMinimizer, NonFiniteTrialEnergiesAreRejectedByTheLineSearch) {
  struct Recorded : BarrierProblem {
    int non_finite_trials = 0;
    double energy() override {
      const double e = BarrierProblem::energy();
      non_finite_trials += !std::isfinite(e);
      return e;
    }
  } p;
  p.x[0] = -1;
  NewtonOptions o;
  o.rtol = 1e-12;
  const SolveResult r = NewtonMinimizer(o).solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_GE(p.non_finite_trials, 1) << "the premise: a trial step reached the barrier";
  EXPECT_NEAR(p.x[0], (5 - std::sqrt(5.0)) / 2, 1e-12);
  EXPECT_NEAR(r.energy, -std::log(2 - p.x[0]) + 0.5 * (p.x[0] - 3) * (p.x[0] - 3), 1e-15);
  for (double residual : r.residual_history) EXPECT_TRUE(std::isfinite(residual));
}

TEST(NewtonMinimizer, OptionValidationNamesTheOptionAndValue) {
  auto expect_bad = [](const NewtonOptions& o, const std::string& text) {
    try {
      NewtonMinimizer n(o);
      ADD_FAILURE() << "no exception for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  NewtonOptions o;
  o.rtol = 0.0;
  expect_bad(o, "rtol = 0");
  o = {};
  o.rtol = -1e-3;
  expect_bad(o, "rtol = -0.001");
  o = {};
  o.decrement_tolerance = 0.0;
  expect_bad(o, "decrement_tolerance");
  o = {};
  o.max_iterations = 0;
  expect_bad(o, "max_iterations = 0");
  o = {};
  o.armijo_c1 = 1.0;
  expect_bad(o, "armijo_c1 = 1");
  o = {};
  o.armijo_c1 = 0.0;
  expect_bad(o, "armijo_c1");
  o = {};
  o.backtracking = 1.5;
  expect_bad(o, "backtracking = 1.5");
  o = {};
  o.min_step = 0.0;
  expect_bad(o, "min_step");
  o = {};
  o.regularization = -1.0;
  expect_bad(o, "regularization");
  o = {};
  o.max_step = 0.0;
  expect_bad(o, "max_step");
  o = {};
  o.stability_shift = -1.0;
  expect_bad(o, "stability_shift");
  o = {};
  o.cholesky.shift_growth = 0.5;
  expect_bad(o, "shift_growth");
  EXPECT_NO_THROW(NewtonMinimizer(NewtonOptions{}));
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

// Internal options are checked like scene keys: every problem at once, each naming the
// option, its value and its bound.
TEST(NewtonMinimizer, OptionsOutOfTheirBoundsAreRefusedTogether) {
  NewtonOptions o;
  o.rtol = 0;
  o.max_step = -1;
  o.cholesky.max_shift = 0.5 * o.cholesky.initial_shift;
  try {
    NewtonMinimizer minimizer(o);
    FAIL() << "invalid options were accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("newton option rtol = 0: must be > 0"), std::string::npos) << what;
    EXPECT_NE(what.find("newton option max_step = -1: must be > 0"), std::string::npos) << what;
  }
  o = NewtonOptions{};
  o.cholesky.max_shift = 0.5 * o.cholesky.initial_shift;
  EXPECT_THROW(NewtonMinimizer{o}, InputError);
  o = NewtonOptions{};
  o.armijo_c1 = std::nan("");
  EXPECT_THROW(NewtonMinimizer{o}, InputError);
}

}  // namespace
}  // namespace tangle
