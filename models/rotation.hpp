#pragma once
// Rotation kinematics shared by the terms, templated on the scalar type so that the same
// code runs in double (energies, forces) and in forward-mode dual numbers (exact Hessians).
// Conventions: a quaternion maps body to world; a sphere's rotational degree of freedom is
// the LEFT (spatial) incremental rotation vector theta, R <- exp([theta]x) R, at theta = 0.
#include <cmath>

#include "src/core/lanes.hpp"
#include "src/core/types.hpp"

namespace tangle {

template <class T>
using Vec3T = Eigen::Matrix<T, 3, 1>;

/// Plain value of a scalar (identity for double; the dual-number overload lives in stencil.hpp).
inline double value_of(double x) { return x; }

/// a . b summed as (a0 b0 + a1 b1) + a2 b2 on every scalar type. Eigen's order depends on
/// whether it vectorises the scalar, and a kernel on Lanes must give each lane double's bits.
template <class T>
T dot(const Vec3T<T>& a, const Vec3T<T>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

template <class T>
T squared_norm(const Vec3T<T>& a) {
  return dot(a, a);
}

/// Quaternion (w, v) on a generic scalar. Only products and rotations are needed.
template <class T>
struct QuatT {
  T w;
  Vec3T<T> v;

  static QuatT from(const Quat& q) { return {T(q.w()), q.vec().template cast<T>()}; }
  QuatT conj() const { return {w, -v}; }
  QuatT operator*(const QuatT& o) const { return {w * o.w - dot(v, o.v), w * o.v + o.w * v + v.cross(o.v)}; }
  /// R p for a unit (or first-order unit) quaternion: p + 2w (v x p) + 2 v x (v x p).
  Vec3T<T> rotate(const Vec3T<T>& p) const {
    const Vec3T<T> c = v.cross(p);
    return p + T(2) * (w * c + v.cross(c));
  }
};

/// Is u = s^2 / w^2 < 1e-3 (angle below 0.063 rad), where log_map takes its series?
template <class T>
bool in_log_series(const T& w, const T& s2) {
  return s2 < T(1e-3) * w * w;
}

/// 2 atan(s/w)/s for w > 0 and u = (s/w)^2 < 1e-3: (2/w)(1 - u/3 + u^2/5 - ...), truncated
/// after u^4 with a relative error below u^5/11 < 1e-16.
template <class T>
T log_series_factor(const T& w, const T& s2) {
  const T inv_w = T(1) / w;
  const T u = s2 * inv_w * inv_w;
  return T(2) * inv_w * (T(1) - u * (T(1.0 / 3) - u * (T(1.0 / 5) - u * (T(1.0 / 7) - u * T(1.0 / 9)))));
}

/// Rotation vector of a unit quaternion, log(q) = 2 atan2(|v|, w) v/|v|, shortest path
/// (angle in [0, pi]). Small-angle series in |v|^2 keeps first derivatives exact at q = 1.
template <class T>
Vec3T<T> log_map(QuatT<T> q) {
  using std::atan2;
  using std::sqrt;
  if (q.w < T(0)) q = {-q.w, -q.v};
  const T s2 = squared_norm(q.v);
  if (in_log_series(q.w, s2)) return log_series_factor(q.w, s2) * q.v;
  const T s = sqrt(s2);
  return (T(2) * atan2(s, q.w) / s) * q.v;
}

/// c(phi) = (1 - (phi/2) cot(phi/2)) / phi^2 for phi^2 < 1e-2, by its series through phi^6
/// (the next term is below 1e-16 there).
template <class T>
T left_jacobian_series_coefficient(const T& p2) {
  return T(1.0 / 12) + p2 * (T(1.0 / 720) + p2 * (T(1.0 / 30240) + p2 * T(1.0 / 1209600)));
}

/// u + 1/2 phi x u + c phi x (phi x u).
template <class T>
Vec3T<T> left_jacobian_inverse_transpose_combine(const Vec3T<T>& phi, const Vec3T<T>& u, const T& c) {
  const Vec3T<T> pu = phi.cross(u);
  return u + T(0.5) * pu + c * phi.cross(pu);
}

/// J_l^{-T}(phi) u = u + 1/2 phi x u + c(phi) phi x (phi x u), with
/// c = (1 - (phi/2) cot(phi/2)) / phi^2 (-> 1/12 at phi = 0); J_l the left Jacobian of SO(3).
template <class T>
Vec3T<T> left_jacobian_inverse_transpose_apply(const Vec3T<T>& phi, const Vec3T<T>& u) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T p2 = squared_norm(phi);
  if (p2 < T(1e-2)) return left_jacobian_inverse_transpose_combine(phi, u, left_jacobian_series_coefficient(p2));
  const T p = sqrt(p2);
  const T h = p / T(2);
  return left_jacobian_inverse_transpose_combine(phi, u, (T(1) - h * cos(h) / sin(h)) / p2);
}

/// log_map on Lanes: every lane must be in the series (w > 0 and in_log_series), which the
/// caller checks per lane.
inline Vec3T<Lanes> log_map(const QuatT<Lanes>& q) { return log_series_factor(q.w, squared_norm(q.v)) * q.v; }

/// left_jacobian_inverse_transpose_apply on Lanes, for rotation vectors from log_map on Lanes
/// (angles below 0.063 rad, inside the series' phi^2 < 1e-2).
inline Vec3T<Lanes> left_jacobian_inverse_transpose_apply(const Vec3T<Lanes>& phi, const Vec3T<Lanes>& u) {
  return left_jacobian_inverse_transpose_combine(phi, u, left_jacobian_series_coefficient(squared_norm(phi)));
}

/// Exponential map of a rotation vector to a unit quaternion (double only; for state updates):
/// (cos(a/2), sin(a/2) theta/a), a = |theta|; below a = 0.01 rad by series exact to rounding.
inline Quat exp_map(const Vec3& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 < 1e-4) {
    const double c = 1 - a2 * (1.0 / 8 - a2 / 384);   // cos(a/2), next term a^6/46080
    const double s = 0.5 - a2 * (1.0 / 48 - a2 / 3840);  // sin(a/2)/a, next term a^6/645120
    return Quat(c, s * theta.x(), s * theta.y(), s * theta.z());
  }
  const double a = std::sqrt(a2);
  return Quat(Eigen::AngleAxisd(a, theta / a));
}

}  // namespace tangle
