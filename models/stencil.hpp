#pragma once
// Exact Hessians of a stencil from its analytic gradient, by forward-mode dual numbers.
//
// A term writes its gradient once, templated on the scalar, as a function of the stencil's
// sphere positions x_s and orientations q_s. Seeding x_s + dx_s and q_s <- (1, theta_s/2) q_s
// (the first-order left perturbation) gives the Jacobian D of the gradient. Because the left
// perturbations of one sphere do not commute, the true Hessian of theta -> E(exp([theta]x) R)
// at theta = 0 is D + 1/2 [g_theta]x on each rotation-rotation diagonal block (g_theta the
// torque-gradient of that sphere); the off-diagonal and translation blocks of D are exact.
// Dof layout per sphere: [x (3), theta (3)].
#include <ceres/jet.h>

#include "models/rotation.hpp"

namespace tangle {

template <int N>
double value_of(const ceres::Jet<double, N>& x) {
  return x.a;
}

/// Hessian (6S x 6S) of the energy whose gradient is grad(x[], q[]) -> Matrix<T, 6S, 1>.
/// Flattened (every call inside inlined, the gradient included): the compiler otherwise keeps
/// each Jet operation an out-of-line loop over the 6S derivatives, which doubles the cost.
template <int S, class Gradient>
[[gnu::flatten]] Eigen::Matrix<double, 6 * S, 6 * S> hessian_by_dual(const Vec3* x, const Quat* q, Gradient&& grad) {
  constexpr int N = 6 * S;
  using J = ceres::Jet<double, N>;
  Vec3T<J> xs[S];
  QuatT<J> qs[S];
  for (int s = 0; s < S; ++s) {
    Vec3T<J> half_theta;
    for (int k = 0; k < 3; ++k) {
      xs[s][k] = J(x[s][k], 6 * s + k);
      half_theta[k] = J(0.0, 6 * s + 3 + k) * 0.5;
    }
    qs[s] = QuatT<J>{J(1.0), half_theta} * QuatT<J>::from(q[s]);
  }
  const Eigen::Matrix<J, N, 1> g = grad(xs, qs);
  Eigen::Matrix<double, N, N> h;
  for (int r = 0; r < N; ++r) h.row(r) = g[r].v.transpose();
  for (int s = 0; s < S; ++s) {
    const Vec3 gt(g[6 * s + 3].a, g[6 * s + 4].a, g[6 * s + 5].a);
    h.template block<3, 3>(6 * s + 3, 6 * s + 3) += 0.5 * skew(gt);
  }
  return h;
}

/// Hessian (3S x 3S) over the rotations only of an energy that depends on the orientations
/// alone, from its rotation gradient grad(q[]) -> Matrix<T, 3S, 1> (same rule as above, with
/// dual numbers of 3S derivatives).
template <int S, class Gradient>
[[gnu::flatten]] Eigen::Matrix<double, 3 * S, 3 * S> rotation_hessian_by_dual(const Quat* q, Gradient&& grad) {
  constexpr int N = 3 * S;
  using J = ceres::Jet<double, N>;
  QuatT<J> qs[S];
  for (int s = 0; s < S; ++s) {
    Vec3T<J> half_theta;
    for (int k = 0; k < 3; ++k) half_theta[k] = J(0.0, 3 * s + k) * 0.5;
    qs[s] = QuatT<J>{J(1.0), half_theta} * QuatT<J>::from(q[s]);
  }
  const Eigen::Matrix<J, N, 1> g = grad(qs);
  Eigen::Matrix<double, N, N> h;
  for (int r = 0; r < N; ++r) h.row(r) = g[r].v.transpose();
  for (int s = 0; s < S; ++s) {
    const Vec3 gt(g[3 * s].a, g[3 * s + 1].a, g[3 * s + 2].a);
    h.template block<3, 3>(3 * s, 3 * s) += 0.5 * skew(gt);
  }
  return h;
}

}  // namespace tangle
