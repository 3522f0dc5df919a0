// Finite-difference checks of the analytic test problems (gradients and Hessians), and of the
// left-perturbation identity dg = (H - 1/2 [g_theta]x) dtheta that KinsolSolver relies on.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "tests/solvers/analytic_problems.hpp"

namespace tangle {
namespace {

using namespace tangle::test;

/// Central differences of the energy and of the gradient along each dof through the
/// problem's own retraction; returns (gradient error, derivative-of-gradient matrix D).
template <class P>
std::pair<double, Eigen::MatrixXd> finite_differences(P& p, double eps) {
  const Index n = p.size();
  Eigen::VectorXd g0, gp, gm;
  p.gradient(g0);
  Eigen::MatrixXd D(n, n);
  double gerr = 0.0;
  p.save();
  for (Index j = 0; j < n; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[j] = eps;
    p.restore();
    p.apply_step(e);
    const double Ep = p.energy();
    p.gradient(gp);
    p.restore();
    p.apply_step(-e);
    const double Em = p.energy();
    p.gradient(gm);
    gerr = std::max(gerr, std::abs((Ep - Em) / (2 * eps) - g0[j]));
    D.col(j) = (gp - gm) / (2 * eps);
  }
  p.restore();
  return {gerr, D};
}

TEST(AnalyticProblems, GradientsAndHessiansMatchFiniteDifferences) {
  {
    RosenbrockProblem p;
    p.x << 0.3, -0.4;
    auto [gerr, D] = finite_differences(p, 1e-6);
    SpMat H;
    p.hessian(H);
    EXPECT_LT(gerr, 1e-6);
    EXPECT_LT((D - Eigen::MatrixXd(H)).cwiseAbs().maxCoeff(), 1e-5);
  }
  {
    DoubleWellChain p(5);
    p.x << 0.3, -0.2, 0.9, 1.4, -1.1;
    auto [gerr, D] = finite_differences(p, 1e-6);
    SpMat H;
    p.hessian(H);
    EXPECT_LT(gerr, 1e-8);
    EXPECT_LT((D - Eigen::MatrixXd(H)).cwiseAbs().maxCoeff(), 1e-7);
  }
  {
    VonMisesTruss p(1.0, 0.5, 100.0, 3.0);
    p.x << 0.1, 0.2;
    auto [gerr, D] = finite_differences(p, 1e-6);
    SpMat H;
    p.exact_hessian(H);
    EXPECT_LT(gerr, 1e-6);
    EXPECT_LT((D - Eigen::MatrixXd(H)).cwiseAbs().maxCoeff(), 1e-5);
    p.hessian(H);  // projected: PSD
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(H)).eigenvalues().minCoeff(), -1e-12);
  }
}

TEST(AnalyticProblems, SpringNetworkDerivatives) {
  SpringNetwork p(3, 10.0, 1.0);
  for (Index i = 0; i < p.x.size(); ++i) p.x[i] += 0.05 * std::sin(3.0 * static_cast<double>(i));
  auto [gerr, D] = finite_differences(p, 1e-6);
  SpMat H;
  p.exact_hessian(H);
  EXPECT_LT(gerr, 1e-7);
  EXPECT_LT((D - Eigen::MatrixXd(H)).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(AnalyticProblems, RigidBodyLeftPerturbationDerivatives) {
  RigidBodyProblem p = make_rigid_body(Eigen::Vector3d(0.3, -0.2, 0.5), exp_so3(Eigen::Vector3d(0.9, -1.1, 0.6)));
  p.x << -0.1, 0.4, 0.2;
  p.R = exp_so3(Eigen::Vector3d(-0.3, 0.2, 1.2));
  auto [gerr, D] = finite_differences(p, 1e-6);
  EXPECT_LT(gerr, 1e-8);
  SpMat H;
  p.exact_hessian(H);
  Eigen::VectorXd g;
  p.gradient(g);
  Eigen::MatrixXd expected = Eigen::MatrixXd(H);
  expected.block<3, 3>(3, 3) -= 0.5 * skew(g.tail<3>());  // D = H - 1/2 [g_theta]x
  EXPECT_LT((D - expected).cwiseAbs().maxCoeff(), 1e-7);
  // The symmetric part of D is the exact Hessian.
  EXPECT_LT((0.5 * (D + D.transpose()) - Eigen::MatrixXd(H)).cwiseAbs().maxCoeff(), 1e-7);
  // The Gauss-Newton Hessian is PSD.
  p.hessian(H);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(H)).eigenvalues().minCoeff(), -1e-12);
}

}  // namespace
}  // namespace tangle
