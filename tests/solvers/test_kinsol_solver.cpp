// KinsolSolver on analytic problems, and agreement with NewtonMinimizer.
#include <gtest/gtest.h>

#include "solvers/kinsol_solver.hpp"
#include "solvers/newton_minimizer.hpp"
#include "src/core/errors.hpp"
#include "tests/solvers/analytic_problems.hpp"

namespace tangle {
namespace {

using namespace tangle::test;

TEST(KinsolSolver, ConvexQuadratic) {
  QuadraticProblem p(40);
  KinsolOptions o;
  o.rtol = 1e-12;
  const SolveResult r = KinsolSolver(o).solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  const Eigen::VectorXd x_star = Eigen::MatrixXd(p.A).ldlt().solve(p.b);
  EXPECT_LT((p.x - x_star).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(r.iterations, 2);
  EXPECT_EQ(r.stability, Stability::Stable);
}

TEST(KinsolSolver, RosenbrockSameMinimumAsNewton) {
  // KINSOL's line search on ||F|| (with its beta condition) crawls along the curved valley
  // from the classic start: it needs about 230 iterations where the energy-based Newton
  // minimiser needs about 20.
  KinsolOptions ko;
  ko.rtol = 1e-12;
  ko.max_iterations = 500;
  RosenbrockProblem pk;
  const SolveResult rk = KinsolSolver(ko).solve(pk);
  ASSERT_TRUE(rk.converged) << rk.reason << ": " << rk.diagnosis;
  NewtonOptions no;
  no.rtol = 1e-12;
  RosenbrockProblem pn;
  const SolveResult rn = NewtonMinimizer(no).solve(pn);
  ASSERT_TRUE(rn.converged) << rn.reason << ": " << rn.diagnosis;
  EXPECT_LT((pk.x - pn.x).norm() / pn.x.norm(), 1e-8);
  EXPECT_NEAR(pk.x[0], 1.0, 1e-10);
  EXPECT_NEAR(pk.x[1], 1.0, 1e-10);
  EXPECT_EQ(rk.stability, Stability::Stable);
  EXPECT_GT(rk.function_evaluations, rk.iterations);
  EXPECT_EQ(rk.residual_history.size(), static_cast<size_t>(rk.linear_solves) + 1);
}

TEST(KinsolSolver, SpringNetworkSameSolutionAsNewton) {
  SpringNetwork pk(4, 100.0, 10.0);
  KinsolOptions ko;
  ko.rtol = 1e-12;
  const SolveResult rk = KinsolSolver(ko).solve(pk);
  ASSERT_TRUE(rk.converged) << rk.reason << ": " << rk.diagnosis;
  EXPECT_EQ(rk.stability, Stability::Stable);
  SpringNetwork pn(4, 100.0, 10.0);
  NewtonOptions no;
  no.rtol = 1e-12;
  const SolveResult rn = NewtonMinimizer(no).solve(pn);
  ASSERT_TRUE(rn.converged) << rn.reason << ": " << rn.diagnosis;
  EXPECT_LT((pk.x - pn.x).norm() / pn.x.norm(), 1e-8);
  EXPECT_NEAR(rk.energy, rn.energy, 1e-10 * std::abs(rn.energy));
}

TEST(KinsolSolver, RigidBodySameSolutionAsNewtonAndQuadraticConvergence) {
  // The fixed-base parametrisation R = exp([u_theta]) R0 with the Jacobian (H - 1/2 [g]x) J_l:
  // quadratic convergence of KINSOL's residual checks that Jacobian.
  const Eigen::Vector3d x_star(0.3, -0.2, 0.5);
  const Eigen::Matrix3d R_star = exp_so3(Eigen::Vector3d(0.9, -1.1, 0.6));
  RigidBodyProblem pk = make_rigid_body(x_star, R_star);
  KinsolOptions ko;
  ko.rtol = 1e-12;
  const SolveResult rk = KinsolSolver(ko).solve(pk);
  ASSERT_TRUE(rk.converged) << rk.reason << ": " << rk.diagnosis;
  EXPECT_EQ(rk.stability, Stability::Stable);
  EXPECT_LT((pk.x - x_star).norm(), 1e-10);
  EXPECT_LT((pk.R - R_star).norm(), 1e-10);

  RigidBodyProblem pn = make_rigid_body(x_star, R_star);
  NewtonOptions no;
  no.rtol = 1e-12;
  const SolveResult rn = NewtonMinimizer(no).solve(pn);
  ASSERT_TRUE(rn.converged) << rn.reason << ": " << rn.diagnosis;
  EXPECT_LT((pk.x - pn.x).norm() / pn.x.norm(), 1e-8);
  EXPECT_LT((pk.R.transpose() * pn.R - Eigen::Matrix3d::Identity()).norm(), 1e-8);

  const std::vector<double>& h = rk.residual_history;
  int samples = 0;
  for (size_t i = 0; i + 1 < h.size(); ++i)
    if (h[i] < 1e-2 && h[i + 1] > 1e-14) {
      EXPECT_LT(h[i + 1], 20.0 * h[i] * h[i]) << "iterate " << i;
      ++samples;
    }
  EXPECT_GE(samples, 1);
}

TEST(KinsolSolver, WithoutTheRotationCorrectionsTheJacobianIsInconsistent) {
  // Same body, but the rotation is declared as a translation triplet (so KINSOL uses the
  // bare Hessian as the Jacobian of the fixed-base residual). It may still converge, but
  // not quadratically: this guards the correction terms tested above.
  struct Bare : RigidBodyProblem {
    using RigidBodyProblem::RigidBodyProblem;
    std::vector<Index> rotation_blocks() const override { return {}; }
  };
  const Eigen::Matrix3d R_star = exp_so3(Eigen::Vector3d(0.9, -1.1, 0.6));
  RigidBodyProblem base = make_rigid_body(Eigen::Vector3d(0.3, -0.2, 0.5), R_star);
  Bare pk(base.a, base.b, base.k);
  KinsolOptions ko;
  ko.rtol = 1e-12;
  const SolveResult bare = KinsolSolver(ko).solve(pk);
  RigidBodyProblem pc = base;
  const SolveResult corrected = KinsolSolver(ko).solve(pc);
  ASSERT_TRUE(corrected.converged);
  EXPECT_TRUE(!bare.converged || bare.iterations > corrected.iterations)
      << "bare " << bare.iterations << " vs " << corrected.iterations;
}

TEST(KinsolSolver, VonMisesTrussSaddleIsFlaggedUnstable) {
  const double a = 1.0, h = 0.5, k = 100.0;
  VonMisesTruss t(a, h, k, 0.0);
  t.P = 0.8 * t.limit_load();
  double lo = 1e-9, hi = t.limit_height();
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (t.load_at(mid) < t.P ? lo : hi) = mid;
  }
  const double y2 = 0.5 * (lo + hi);
  t.x << 0.0, y2 - 1e-3;
  KinsolOptions ko;
  ko.rtol = 1e-12;
  const SolveResult r = KinsolSolver(ko).solve(t);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_NEAR(t.x[1], y2, 1e-9);  // KINSOL lands on the root next to it: the saddle
  EXPECT_EQ(r.stability, Stability::Unstable);
  EXPECT_NE(r.diagnosis.find("unstable"), std::string::npos);
  // The same state is a saddle: negative curvature in y, positive in x.
  const Eigen::Matrix2d H = t.dense_hessian(false);
  EXPECT_LT(H(1, 1), 0.0);
  EXPECT_GT(H(0, 0), 0.0);

  // The minimiser from the same start descends to the far stable branch.
  t.x << 0.0, y2 - 1e-3;
  NewtonOptions no;
  no.rtol = 1e-12;
  no.max_iterations = 200;
  const SolveResult rn = NewtonMinimizer(no).solve(t);
  ASSERT_TRUE(rn.converged) << rn.reason << ": " << rn.diagnosis;
  EXPECT_EQ(rn.stability, Stability::Stable);
  EXPECT_LT(t.x[1], -h);
}

TEST(KinsolSolver, JacobianRegularizationRemovesAFloppyModeFromTheSteps) {
  // E = 1/2 (x0 - 1)^2: x1 is a floppy mode and the Jacobian diag(1, 0) is singular.
  QuadraticProblem p(2);
  p.A = dense_to_sparse(Eigen::Matrix2d(Eigen::Vector2d(1.0, 0.0).asDiagonal()));
  p.b << 1.0, 0.0;
  KinsolOptions o;
  o.rtol = 1e-12;
  p.x << 0.0, 0.5;
  EXPECT_FALSE(KinsolSolver(o).solve(p).converged);  // KLU refuses the singular Jacobian
  o.jacobian_regularization = 1e-8;
  p.x << 0.0, 0.5;
  const SolveResult r = KinsolSolver(o).solve(p);
  ASSERT_TRUE(r.converged) << r.reason << ": " << r.diagnosis;
  EXPECT_NEAR(p.x[0], 1.0, 1e-10);
  EXPECT_NEAR(p.x[1], 0.5, 1e-10);  // the floppy dof is left where it was
}

TEST(KinsolSolver, JacobianRegularizationLeavesTheStabilityVerdictAlone) {
  // A saddle flatter than the regularisation: H = [[1, 1], [1, 1 - 1e-9]] has eigenvalues
  // ~2 and ~-5e-10. H + 1e-8 diag(|H_ii|) is positive definite, so a stability check on the
  // regularised Jacobian would call the root x = 0 stable; the check is on H itself.
  QuadraticProblem p(2);
  Eigen::Matrix2d H;
  H << 1.0, 1.0, 1.0, 1.0 - 1e-9;
  p.A = dense_to_sparse(H);
  p.b.setZero();
  for (double r : {0.0, 1e-8}) {
    KinsolOptions o;
    o.rtol = 1e-10;
    o.jacobian_regularization = r;
    p.x << 0.01, 0.01;
    const SolveResult res = KinsolSolver(o).solve(p);
    ASSERT_TRUE(res.converged) << "r = " << r << ": " << res.reason << ": " << res.diagnosis;
    EXPECT_EQ(res.stability, Stability::Unstable) << "r = " << r;
  }
}

TEST(KinsolSolver, FailureIsDiagnosedWithTheFlagName) {
  const Eigen::Matrix3d R_star = exp_so3(Eigen::Vector3d(0.9, -1.1, 0.6));
  RigidBodyProblem p = make_rigid_body(Eigen::Vector3d(0.3, -0.2, 0.5), R_star);
  KinsolOptions o;
  o.max_iterations = 1;
  o.rtol = 1e-14;
  const SolveResult r = KinsolSolver(o).solve(p);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.diagnosis.find("KIN_MAXITER_REACHED"), std::string::npos) << r.diagnosis;
  EXPECT_NE(r.diagnosis.find("body"), std::string::npos) << r.diagnosis;
  EXPECT_EQ(r.stability, Stability::NotChecked);
}

TEST(KinsolSolver, OptionValidationNamesTheOption) {
  auto expect_bad = [](const KinsolOptions& o, const std::string& text) {
    try {
      KinsolSolver s(o);
      ADD_FAILURE() << "no exception for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  KinsolOptions o;
  o.rtol = 0.0;
  expect_bad(o, "rtol = 0");
  o = {};
  o.max_iterations = 0;
  expect_bad(o, "max_iterations = 0");
  o = {};
  o.scaled_step_tol = -1.0;
  expect_bad(o, "scaled_step_tol");
  o = {};
  o.max_newton_step = 0.0;
  expect_bad(o, "max_newton_step");
  o = {};
  o.stability_shift = -1.0;
  expect_bad(o, "stability_shift");
}

}  // namespace
}  // namespace tangle
