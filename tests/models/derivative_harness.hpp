#pragma once
// One derivative harness for every term of the energy. A Stencil is a term evaluated on a few
// spheres (state x_s, q_s); dof layout per sphere [x (3), theta (3)], rotations perturbed
// through the exponential map on the left, q <- exp(theta) q.
//
// Checks (tolerances are relative, on the "energy-normalised" scale: a translation entry is
// multiplied by the stencil length L per translational index, so gradient and Hessian
// entries of mixed units compare on one scale):
//  - gradient vs central finite differences of the energy, |g - g_fd| <= grad_rtol * max|g_fd|;
//  - refusal of an accidental zero gradient (zero analytic gradient where FD is not), and a
//    non-zero gradient where the regime must load;
//  - Hessian vs central differences of the analytic gradient plus 1/2 [g_theta]x on the
//    rotation diagonal blocks (hess_rtol), and independently vs second differences of the
//    energy (hess_energy_rtol), which verifies that correction;
//  - symmetry of the Hessian (1e-10);
//  - objectivity: a rigidly moved copy of the stencil has the same energy (1e-11 relative)
//    and the rotated gradient (1e-9 relative).
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "models/rotation.hpp"

namespace tangle::test {

struct StencilState {
  std::vector<Vec3> x;
  std::vector<Quat> q;
  int spheres() const { return static_cast<int>(x.size()); }
};

struct Stencil {
  std::string name;
  StencilState state;
  double length = 1;  ///< L: translational finite-difference step is step * L
  std::function<double(const StencilState&)> energy;
  std::function<Eigen::VectorXd(const StencilState&)> gradient;
  std::function<Eigen::MatrixXd(const StencilState&)> hessian;
};

struct HarnessOptions {
  double step = 1e-6;             ///< FD step (relative to L for x, in rad for theta)
  double energy_step = 1e-4;      ///< step of the energy second differences
  double grad_rtol = 1e-6;
  double grad_atol = 0;           ///< absolute floor, energy-normalised [J] (states with E = 0)
  double hess_rtol = 1e-5;
  double hess_energy_rtol = 2e-4;
  bool must_load = true;          ///< the regime must produce a non-zero gradient
};

/// State with dof k moved by h (x: h L; theta: q <- exp(h e) q).
inline StencilState perturbed(const StencilState& s, int dof, double h, double L) {
  StencilState p = s;
  const int sphere = dof / 6, k = dof % 6;
  if (k < 3) {
    p.x[sphere][k] += h * L;
  } else {
    p.q[sphere] = (exp_map(h * Vec3::Unit(k - 3)) * p.q[sphere]).normalized();
  }
  return p;
}

/// State with dofs k, l moved by hk, hl; two rotations of one sphere combine into one
/// rotation vector (the Hessian is that of theta -> E(exp([theta]x) R)).
inline StencilState perturbed2(const StencilState& s, int k, double hk, int l, double hl, double L) {
  if (k / 6 == l / 6 && k % 6 >= 3 && l % 6 >= 3) {
    StencilState p = s;
    const Vec3 th = hk * Vec3::Unit(k % 6 - 3) + hl * Vec3::Unit(l % 6 - 3);
    p.q[k / 6] = (exp_map(th) * p.q[k / 6]).normalized();
    return p;
  }
  return perturbed(perturbed(s, k, hk, L), l, hl, L);
}

/// Energy-normalising weight of dof k: L for translations, 1 for rotations.
inline double weight(int dof, double L) { return dof % 6 < 3 ? L : 1.0; }

inline void check_derivatives(const Stencil& st, const HarnessOptions& o = {}) {
  SCOPED_TRACE(st.name);
  const int n = 6 * st.state.spheres();
  const double L = st.length;
  const Eigen::VectorXd g = st.gradient(st.state);
  ASSERT_EQ(g.size(), n);
  ASSERT_TRUE(g.allFinite());
  // gradient vs central differences
  Eigen::VectorXd fd(n), gw(n), fdw(n);
  for (int k = 0; k < n; ++k) {
    const double h = o.step;
    fd[k] = (st.energy(perturbed(st.state, k, h, L)) - st.energy(perturbed(st.state, k, -h, L))) /
            (2 * h * weight(k, L));
    gw[k] = g[k] * weight(k, L);
    fdw[k] = fd[k] * weight(k, L);
  }
  const double gscale = std::max(fdw.cwiseAbs().maxCoeff(), gw.cwiseAbs().maxCoeff());
  const double e0 = std::abs(st.energy(st.state));
  const double floor = 1e-12 * std::max(e0, 1e-300);
  EXPECT_LE((gw - fdw).cwiseAbs().maxCoeff(), o.grad_rtol * gscale + floor + o.grad_atol)
      << "gradient\n" << g.transpose() << "\nfinite differences\n" << fd.transpose();
  if (fdw.cwiseAbs().maxCoeff() > 1e-9 * std::max(e0, 1e-300) + o.grad_atol) {
    EXPECT_GT(g.norm(), 0.0) << "analytic gradient is zero where finite differences are not";
  }
  if (o.must_load) {
    EXPECT_GT(g.norm(), 0.0) << "this regime must load";
  }

  // Hessian vs differences of the analytic gradient (+ left-perturbation correction)
  const Eigen::MatrixXd H = st.hessian(st.state);
  ASSERT_EQ(H.rows(), n);
  ASSERT_TRUE(H.allFinite());
  Eigen::MatrixXd Hfd(n, n);
  for (int k = 0; k < n; ++k) {
    const double h = o.step;
    Hfd.col(k) = (st.gradient(perturbed(st.state, k, h, L)) - st.gradient(perturbed(st.state, k, -h, L))) /
                 (2 * h * weight(k, L));
  }
  for (int s = 0; s < st.state.spheres(); ++s) Hfd.block<3, 3>(6 * s + 3, 6 * s + 3) += 0.5 * skew(g.segment<3>(6 * s + 3));
  Eigen::MatrixXd Hw(n, n), Hfdw(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      Hw(r, c) = H(r, c) * weight(r, L) * weight(c, L);
      Hfdw(r, c) = Hfd(r, c) * weight(r, L) * weight(c, L);
    }
  const double hscale = std::max(Hw.cwiseAbs().maxCoeff(), Hfdw.cwiseAbs().maxCoeff());
  EXPECT_LE((Hw - Hfdw).cwiseAbs().maxCoeff(), o.hess_rtol * hscale + floor) << "Hessian\n" << H << "\nFD\n" << Hfd;
  EXPECT_LE((Hw - Hw.transpose()).cwiseAbs().maxCoeff(), 1e-10 * hscale + floor) << "Hessian is not symmetric";

  // Hessian vs second differences of the energy (independent of the correction term)
  double worst = 0;
  const double he = o.energy_step;
  for (int k = 0; k < n; ++k)
    for (int l = k; l < n; ++l) {
      const double e_pp = st.energy(perturbed2(st.state, k, he, l, he, L));
      const double e_pm = st.energy(perturbed2(st.state, k, he, l, -he, L));
      const double e_mp = st.energy(perturbed2(st.state, k, -he, l, he, L));
      const double e_mm = st.energy(perturbed2(st.state, k, -he, l, -he, L));
      const double d2 = (e_pp - e_pm - e_mp + e_mm) / (4 * he * he);  // already energy-normalised
      worst = std::max(worst, std::abs(d2 - Hw(k, l)));
    }
  EXPECT_LE(worst, o.hess_energy_rtol * hscale + 1e-15 * std::max(e0, 1e-300) / (he * he))
      << "Hessian differs from second differences of the energy";
}

/// Objectivity: `moved` is the same stencil after x -> Q x + c, R -> Q R (with any frozen data
/// moved likewise); its energy is unchanged and its gradient is the rotated one.
inline void check_objectivity(const Stencil& st, const Stencil& moved, const Mat3& Q) {
  SCOPED_TRACE(st.name + " (objectivity)");
  const double e = st.energy(st.state), em = moved.energy(moved.state);
  EXPECT_NEAR(em, e, 1e-11 * std::abs(e) + 1e-300);
  const Eigen::VectorXd g = st.gradient(st.state), gm = moved.gradient(moved.state);
  double scale = 0, err = 0;
  for (int s = 0; s < st.state.spheres(); ++s)
    for (int b = 0; b < 2; ++b) {
      const double w = b == 0 ? st.length : 1.0;
      const Vec3 expect = Q * g.segment<3>(6 * s + 3 * b);
      scale = std::max(scale, w * expect.norm());
      err = std::max(err, w * (gm.segment<3>(6 * s + 3 * b) - expect).norm());
    }
  EXPECT_LE(err, 1e-9 * scale + 1e-300);
}

/// Rigidly moved copy of a state.
inline StencilState moved_state(const StencilState& s, const Mat3& Q, const Vec3& c) {
  StencilState m = s;
  const Quat qQ(Q);
  for (int k = 0; k < s.spheres(); ++k) {
    m.x[k] = Q * s.x[k] + c;
    m.q[k] = (qQ * s.q[k]).normalized();
  }
  return m;
}

}  // namespace tangle::test
