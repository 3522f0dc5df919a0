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

/// Hessian of the energy whose gradient is grad(x[], q[]) -> Matrix<T, D S, 1>, D = 6 (dofs
/// [x, theta] per sphere) or, with Rotations = true, D = 3 (theta only: an energy of the
/// orientations alone, whose dual numbers then carry half the derivatives; x[] is passed as
/// constants). Flattened (every call inside inlined, the gradient included): the compiler
/// otherwise keeps each Jet operation an out-of-line loop over the derivatives, which doubles
/// the cost.
template <int S, bool Rotations = false, class Gradient>
[[gnu::flatten]] Eigen::Matrix<double, (Rotations ? 3 : 6) * S, (Rotations ? 3 : 6) * S> hessian_by_dual(
    const Vec3* x, const Quat* q, Gradient&& grad) {
  constexpr int D = Rotations ? 3 : 6;  // dofs per sphere
  constexpr int R = Rotations ? 0 : 3;  // offset of theta in a sphere's block
  constexpr int N = D * S;
  using J = ceres::Jet<double, N>;
  Vec3T<J> xs[S];
  QuatT<J> qs[S];
  for (int s = 0; s < S; ++s) {
    Vec3T<J> half_theta;
    for (int k = 0; k < 3; ++k) {
      xs[s][k] = Rotations ? J(x[s][k]) : J(x[s][k], D * s + k);
      half_theta[k] = J(0.0, D * s + R + k) * 0.5;
    }
    qs[s] = QuatT<J>{J(1.0), half_theta} * QuatT<J>::from(q[s]);
  }
  const Eigen::Matrix<J, N, 1> g = grad(xs, qs);
  Eigen::Matrix<double, N, N> h;
  for (int r = 0; r < N; ++r) h.row(r) = g[r].v.transpose();
  for (int s = 0; s < S; ++s) {
    const Vec3 gt(g[D * s + R].a, g[D * s + R + 1].a, g[D * s + R + 2].a);
    h.template block<3, 3>(D * s + R, D * s + R) += 0.5 * skew(gt);
  }
  return h;
}

}  // namespace tangle
