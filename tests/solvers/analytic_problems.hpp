#pragma once
// Small analytic MinimizationProblems for the solver tests.
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <cmath>
#include <vector>

#include "solvers/minimization_problem.hpp"

namespace tangle::test {

using Eigen::Index;
using Eigen::VectorXd;
using SpMat = Eigen::SparseMatrix<double>;

/// Dense to sparse keeping every entry (also zeros), so that the pattern never changes.
inline SpMat dense_to_sparse(const Eigen::MatrixXd& A) {
  std::vector<Eigen::Triplet<double>> t;
  for (Index j = 0; j < A.cols(); ++j)
    for (Index i = 0; i < A.rows(); ++i) t.emplace_back(i, j, A(i, j));
  SpMat S(A.rows(), A.cols());
  S.setFromTriplets(t.begin(), t.end());
  return S;
}

/// Base for problems whose state is a plain vector x (all dofs translations): u adds.
class VectorProblem : public MinimizationProblem {
 public:
  explicit VectorProblem(VectorXd x0) : x(std::move(x0)), saved(x) {}
  Index size() const override { return x.size(); }
  void apply_step(const VectorXd& du) override { x += du; }
  void save() override { saved = x; }
  void restore() override { x = saved; }
  double force_scale() const override { return 1.0; }
  double length_scale() const override { return 1.0; }
  VectorXd x, saved;
};

/// (a) E = 1/2 x^T A x - b^T x with A tridiagonal SPD (4 on the diagonal, -1 beside it).
class QuadraticProblem : public VectorProblem {
 public:
  explicit QuadraticProblem(Index n) : VectorProblem(VectorXd::Zero(n)), A(n, n), b(n) {
    std::vector<Eigen::Triplet<double>> t;
    for (Index i = 0; i < n; ++i) {
      t.emplace_back(i, i, 4.0 + 0.1 * static_cast<double>(i));
      if (i + 1 < n) {
        t.emplace_back(i, i + 1, -1.0);
        t.emplace_back(i + 1, i, -1.0);
      }
      b[i] = std::sin(1.0 + static_cast<double>(i));
    }
    A.setFromTriplets(t.begin(), t.end());
  }
  double energy() override { return 0.5 * x.dot(A * x) - b.dot(x); }
  void gradient(VectorXd& g) override { g = A * x - b; }
  void hessian(SpMat& H) override { H = A; }
  SpMat A;
  VectorXd b;
};

/// (b) Rosenbrock: E = (1 - x)^2 + 100 (y - x^2)^2, minimum 0 at (1, 1). hessian() is exact.
class RosenbrockProblem : public VectorProblem {
 public:
  RosenbrockProblem() : VectorProblem(VectorXd(2)) { x << -1.2, 1.0; }
  double energy() override {
    return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
  }
  void gradient(VectorXd& g) override {
    g.resize(2);
    g << -2 * (1 - x[0]) - 400 * x[0] * (x[1] - x[0] * x[0]), 200 * (x[1] - x[0] * x[0]);
  }
  void hessian(SpMat& H) override {
    Eigen::Matrix2d h;
    h << 2 - 400 * (x[1] - x[0] * x[0]) + 800 * x[0] * x[0], -400 * x[0], -400 * x[0], 200;
    H = dense_to_sparse(h);
  }
};

/// (c) Chain of double wells: E = sum 1/4 (x_i^2 - 1)^2 + c/2 sum (x_i - x_{i+1})^2.
/// From x_i = 0.1 the Hessian is negative definite; the minimum reached is x_i = 1.
class DoubleWellChain : public VectorProblem {
 public:
  explicit DoubleWellChain(Index n, double c = 0.1) : VectorProblem(VectorXd::Constant(n, 0.1)), c(c) {}
  double energy() override {
    double e = 0;
    for (Index i = 0; i < x.size(); ++i) e += 0.25 * (x[i] * x[i] - 1) * (x[i] * x[i] - 1);
    for (Index i = 0; i + 1 < x.size(); ++i) e += 0.5 * c * (x[i] - x[i + 1]) * (x[i] - x[i + 1]);
    return e;
  }
  void gradient(VectorXd& g) override {
    g = (x.array() * (x.array().square() - 1)).matrix();
    for (Index i = 0; i + 1 < x.size(); ++i) {
      g[i] += c * (x[i] - x[i + 1]);
      g[i + 1] -= c * (x[i] - x[i + 1]);
    }
  }
  void hessian(SpMat& H) override {  // exact, indefinite near 0
    std::vector<Eigen::Triplet<double>> t;
    for (Index i = 0; i < x.size(); ++i) t.emplace_back(i, i, 3 * x[i] * x[i] - 1);
    for (Index i = 0; i + 1 < x.size(); ++i) {
      t.emplace_back(i, i, c);
      t.emplace_back(i + 1, i + 1, c);
      t.emplace_back(i, i + 1, -c);
      t.emplace_back(i + 1, i, -c);
    }
    H.resize(x.size(), x.size());
    H.setFromTriplets(t.begin(), t.end());
  }
  double c;
};

/// (d) Von Mises truss: two bars of stiffness k from (-a, 0) and (a, 0) to the apex (x, y),
/// rest height h (rest length L0 = sqrt(a^2 + h^2)), dead load P downward on the apex:
///   E = sum_i 1/2 k (|d_i| - L0)^2 + P y.
/// hessian() projects each bar's geometric term to be PSD; exact_hessian() does not.
/// Symmetric equilibria: P = P(y) = 2 k y (L0 / sqrt(a^2 + y^2) - 1); limit point where
/// (a^2 + y^2)^(3/2) = L0 a^2.
class VonMisesTruss : public VectorProblem {
 public:
  VonMisesTruss(double a, double h, double k, double P)
      : VectorProblem(VectorXd(2)), a(a), h(h), k(k), P(P), L0(std::sqrt(a * a + h * h)) {
    x << 0.0, h;
  }
  double energy() override {
    double e = P * x[1];
    for (double s : {-a, a}) {
      const double L = Eigen::Vector2d(x[0] - s, x[1]).norm();
      e += 0.5 * k * (L - L0) * (L - L0);
    }
    return e;
  }
  void gradient(VectorXd& g) override {
    g = VectorXd::Zero(2);
    g[1] = P;
    for (double s : {-a, a}) {
      const Eigen::Vector2d d(x[0] - s, x[1]);
      const double L = d.norm();
      g += k * (L - L0) * d / L;
    }
  }
  void hessian(SpMat& H) override { H = hess(true); }
  void exact_hessian(SpMat& H) override { H = hess(false); }
  double force_scale() const override { return k * a * 0.1; }
  double length_scale() const override { return h; }
  Eigen::Matrix2d dense_hessian(bool project) const {
    Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
    for (double s : {-a, a}) {
      const Eigen::Vector2d d(x[0] - s, x[1]);
      const double L = d.norm();
      const Eigen::Vector2d nn = d / L;
      double geo = (L - L0) / L;
      if (project) geo = std::max(geo, 0.0);
      m += k * (nn * nn.transpose() + geo * (Eigen::Matrix2d::Identity() - nn * nn.transpose()));
    }
    return m;
  }
  /// Load on the symmetric branch at apex height y.
  double load_at(double y) const { return 2 * k * y * (L0 / std::sqrt(a * a + y * y) - 1); }
  double limit_height() const { return std::sqrt(std::pow(L0 * a * a, 2.0 / 3.0) - a * a); }
  double limit_load() const { return load_at(limit_height()); }
  double a, h, k, P, L0;

 private:
  SpMat hess(bool project) const { return dense_to_sparse(dense_hessian(project)); }
};

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
inline Eigen::Matrix3d exp_so3(const Eigen::Vector3d& theta) {
  const double a = theta.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, theta / a).toRotationMatrix();
}

/// (e) A rigid body (position x, orientation R; dofs: translation 0-2, left rotation 3-5)
/// with material points a_k tied by springs to world points b_k:
///   E = 1/2 k sum_k |x + R a_k - b_k|^2.
/// With e_k = x + R a_k - b_k and r_k = R a_k (left perturbation R <- exp([t]) R):
///   g_x = k sum e_k,  g_t = k sum r_k x e_k,
///   H_xx = k n I,  H_xt = -k sum [r_k]x,  H_tt = k sum (-[r_k]x^2 + sym(e_k r_k^T) - (e_k.r_k) I)
/// hessian() is the Gauss-Newton part (without the e_k terms, PSD); exact_hessian() is all.
class RigidBodyProblem : public MinimizationProblem {
 public:
  RigidBodyProblem(std::vector<Eigen::Vector3d> a_pts, std::vector<Eigen::Vector3d> b_pts, double k)
      : a(std::move(a_pts)), b(std::move(b_pts)), k(k) {}
  Index size() const override { return 6; }
  double energy() override {
    double e = 0;
    for (size_t i = 0; i < a.size(); ++i) e += 0.5 * k * (x + R * a[i] - b[i]).squaredNorm();
    return e;
  }
  void gradient(VectorXd& g) override {
    g = VectorXd::Zero(6);
    for (size_t i = 0; i < a.size(); ++i) {
      const Eigen::Vector3d r = R * a[i], e = x + r - b[i];
      g.head<3>() += k * e;
      g.tail<3>() += k * r.cross(e);
    }
  }
  Eigen::Matrix<double, 6, 6> dense_hessian(bool exact) const {
    Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
    for (size_t i = 0; i < a.size(); ++i) {
      const Eigen::Vector3d r = R * a[i], e = x + r - b[i];
      const Eigen::Matrix3d S = skew(r);
      m.block<3, 3>(0, 0) += k * Eigen::Matrix3d::Identity();
      m.block<3, 3>(0, 3) += -k * S;
      m.block<3, 3>(3, 0) += k * S;
      m.block<3, 3>(3, 3) += -k * S * S;
      if (exact)
        m.block<3, 3>(3, 3) +=
            k * (0.5 * (e * r.transpose() + r * e.transpose()) - e.dot(r) * Eigen::Matrix3d::Identity());
    }
    return m;
  }
  void hessian(SpMat& H) override { H = dense_to_sparse(dense_hessian(false)); }
  void exact_hessian(SpMat& H) override { H = dense_to_sparse(dense_hessian(true)); }
  void apply_step(const VectorXd& du) override {
    x += du.head<3>();
    R = exp_so3(du.tail<3>()) * R;
  }
  void save() override { saved_x = x, saved_R = R; }
  void restore() override { x = saved_x, R = saved_R; }
  double force_scale() const override { return k * 1.0; }
  double length_scale() const override { return 1.0; }
  std::vector<Index> rotation_blocks() const override { return {3}; }
  std::string describe_dof(Index i) const override {
    static const char* names[] = {"x", "y", "z", "rotation x", "rotation y", "rotation z"};
    return std::string("body ") + names[i];
  }

  std::vector<Eigen::Vector3d> a, b;
  double k;
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), saved_x = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity(), saved_R = Eigen::Matrix3d::Identity();
};

/// The rigid-body problem whose minimum (E = 0) is at (x_star, R_star), started from (0, I).
inline RigidBodyProblem make_rigid_body(const Eigen::Vector3d& x_star, const Eigen::Matrix3d& R_star) {
  std::vector<Eigen::Vector3d> a = {{1.0, 0.0, 0.0}, {0.0, 0.7, 0.0}, {0.0, 0.0, 0.5}, {0.3, -0.4, 0.2}};
  std::vector<Eigen::Vector3d> b;
  for (const auto& p : a) b.push_back(x_star + R_star * p);
  return RigidBodyProblem(a, b, 2.0);
}

/// (b') Geometrically nonlinear spring network: an m x m grid of nodes (spacing 1) with
/// springs along the grid edges and both diagonals (rest length = initial length, stiffness
/// k), the left column pinned (not dofs), a dead load (0, -f) on each node of the right
/// column. Dofs: (x, y) of the free nodes. hessian() projects each spring's geometric term to
/// be PSD; exact_hessian() does not.
class SpringNetwork : public VectorProblem {
 public:
  SpringNetwork(int m, double k, double f) : VectorProblem(VectorXd()), m(m), k(k), f(f) {
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) ref.emplace_back(i, j);
    auto add = [&](int i0, int j0, int i1, int j1) {
      if (i1 < 0 || i1 >= m || j1 < 0 || j1 >= m) return;
      const int a = i0 * m + j0, b = i1 * m + j1;
      if (i0 == 0 && i1 == 0) return;  // both pinned
      springs.push_back({a, b, (ref[a] - ref[b]).norm()});
    };
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        add(i, j, i + 1, j);
        add(i, j, i, j + 1);
        add(i, j, i + 1, j + 1);
        add(i, j, i + 1, j - 1);
      }
    x.resize(2 * (m * m - m));
    for (int n = m; n < m * m; ++n) x.segment<2>(2 * (n - m)) = ref[n];
    saved = x;
  }
  Eigen::Vector2d pos(int node) const { return node < m ? ref[node] : Eigen::Vector2d(x.segment<2>(2 * (node - m))); }
  int dof(int node) const { return node < m ? -1 : 2 * (node - m); }
  double energy() override {
    double e = 0;
    for (const auto& s : springs) {
      const double L = (pos(s.b) - pos(s.a)).norm();
      e += 0.5 * k * (L - s.L0) * (L - s.L0);
    }
    for (int n = m * (m - 1); n < m * m; ++n) e += f * x[dof(n) + 1];
    return e;
  }
  void gradient(VectorXd& g) override {
    g = VectorXd::Zero(x.size());
    for (const auto& s : springs) {
      const Eigen::Vector2d d = pos(s.b) - pos(s.a);
      const double L = d.norm();
      const Eigen::Vector2d t = k * (L - s.L0) * d / L;
      if (dof(s.a) >= 0) g.segment<2>(dof(s.a)) -= t;
      if (dof(s.b) >= 0) g.segment<2>(dof(s.b)) += t;
    }
    for (int n = m * (m - 1); n < m * m; ++n) g[dof(n) + 1] += f;
  }
  void hessian(SpMat& H) override { H = hess(true); }
  void exact_hessian(SpMat& H) override { H = hess(false); }
  double force_scale() const override { return f; }

  struct Spring {
    int a, b;
    double L0;
  };
  int m;
  double k, f;
  std::vector<Eigen::Vector2d> ref;
  std::vector<Spring> springs;

 private:
  SpMat hess(bool project) const {
    std::vector<Eigen::Triplet<double>> t;
    for (const auto& s : springs) {
      const Eigen::Vector2d d = pos(s.b) - pos(s.a);
      const double L = d.norm();
      const Eigen::Vector2d nn = d / L;
      double geo = (L - s.L0) / L;
      if (project) geo = std::max(geo, 0.0);
      const Eigen::Matrix2d K = k * (nn * nn.transpose() + geo * (Eigen::Matrix2d::Identity() - nn * nn.transpose()));
      const int ia = dof(s.a), ib = dof(s.b);
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) {
          if (ia >= 0) t.emplace_back(ia + r, ia + c, K(r, c));
          if (ib >= 0) t.emplace_back(ib + r, ib + c, K(r, c));
          if (ia >= 0 && ib >= 0) {
            t.emplace_back(ia + r, ib + c, -K(r, c));
            t.emplace_back(ib + r, ia + c, -K(r, c));
          }
        }
    }
    SpMat H(x.size(), x.size());
    H.setFromTriplets(t.begin(), t.end());
    return H;
  }
};

/// A floppy direction: E = 1/2 k (x0 + x1 - 1)^2 + 1/2 k x2^2, singular PSD Hessian.
class FloppyProblem : public VectorProblem {
 public:
  FloppyProblem() : VectorProblem(VectorXd::Zero(3)) { x << 0.3, 2.0, 0.5; }
  double energy() override { return 0.5 * k * std::pow(x[0] + x[1] - 1, 2) + 0.5 * k * x[2] * x[2]; }
  void gradient(VectorXd& g) override {
    g.resize(3);
    g << k * (x[0] + x[1] - 1), k * (x[0] + x[1] - 1), k * x[2];
  }
  void hessian(SpMat& H) override {
    Eigen::Matrix3d h;
    h << k, k, 0, k, k, 0, 0, 0, k;
    H = dense_to_sparse(h);
  }
  double k = 10.0;
};

/// A barrier: E = -log(2 - x) + 1/2 (x - 3)^2 (NaN for x > 2), minimum at (5 - sqrt 5)/2.
/// From x = 0 the full Newton step lands on the barrier (E = +inf).
class BarrierProblem : public VectorProblem {
 public:
  BarrierProblem() : VectorProblem(VectorXd::Zero(1)) {}
  double energy() override { return -std::log(2 - x[0]) + 0.5 * (x[0] - 3) * (x[0] - 3); }
  void gradient(VectorXd& g) override {
    g.resize(1);
    g[0] = 1 / (2 - x[0]) + (x[0] - 3);
  }
  void hessian(SpMat& H) override {
    H.resize(1, 1);
    H.coeffRef(0, 0) = 1 / ((2 - x[0]) * (2 - x[0])) + 1;
  }
};

}  // namespace tangle::test
