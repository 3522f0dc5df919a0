#pragma once
// Rotation kinematics shared by the terms, templated on the scalar type so that the same
// code runs in double (energies, forces) and in forward-mode dual numbers (exact Hessians).
// Conventions: a quaternion maps body to world; a sphere's rotational degree of freedom is
// the LEFT (spatial) incremental rotation vector theta, R <- exp([theta]x) R, at theta = 0.
#include <cmath>

#include "src/core/types.hpp"

namespace tangle {

template <class T>
using Vec3T = Eigen::Matrix<T, 3, 1>;

/// Plain value of a scalar (identity for double; the dual-number overload lives in stencil.hpp).
inline double value_of(double x) { return x; }

/// Quaternion (w, v) on a generic scalar. Only products and rotations are needed.
template <class T>
struct QuatT {
  T w;
  Vec3T<T> v;

  static QuatT from(const Quat& q) { return {T(q.w()), q.vec().template cast<T>()}; }
  QuatT conj() const { return {w, -v}; }
  QuatT operator*(const QuatT& o) const { return {w * o.w - v.dot(o.v), w * o.v + o.w * v + v.cross(o.v)}; }
  /// R p for a unit (or first-order unit) quaternion: p + 2w (v x p) + 2 v x (v x p).
  Vec3T<T> rotate(const Vec3T<T>& p) const {
    const Vec3T<T> c = v.cross(p);
    return p + T(2) * (w * c + v.cross(c));
  }
};

/// Rotation vector of a unit quaternion, log(q) = 2 atan2(|v|, w) v/|v|, shortest path
/// (angle in [0, pi]). Small-angle series in |v|^2 keeps first derivatives exact at q = 1.
template <class T>
Vec3T<T> log_map(QuatT<T> q) {
  using std::atan2;
  using std::sqrt;
  if (q.w < T(0)) q = {-q.w, -q.v};
  const T s2 = q.v.squaredNorm();
  T f;
  if (s2 < T(1e-3) * q.w * q.w) {
    // u = (s/w)^2 < 1e-3 (angle below 0.063 rad): 2 atan(s/w)/s = (2/w)(1 - u/3 + u^2/5 - ...),
    // truncated after u^4 with a relative error below u^5/11 < 1e-16.
    const T inv_w = T(1) / q.w;
    const T u = s2 * inv_w * inv_w;
    f = T(2) * inv_w * (T(1) - u * (T(1.0 / 3) - u * (T(1.0 / 5) - u * (T(1.0 / 7) - u * T(1.0 / 9)))));
  } else {
    const T s = sqrt(s2);
    f = T(2) * atan2(s, q.w) / s;
  }
  return f * q.v;
}

/// J_l^{-T}(phi) u = u + 1/2 phi x u + c(phi) phi x (phi x u), with
/// c = (1 - (phi/2) cot(phi/2)) / phi^2 (-> 1/12 at phi = 0); J_l the left Jacobian of SO(3).
template <class T>
Vec3T<T> left_jacobian_inverse_transpose_apply(const Vec3T<T>& phi, const Vec3T<T>& u) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T p2 = phi.squaredNorm();
  T c;
  if (p2 < T(1e-2)) {
    // Series of (1 - (p/2) cot(p/2)) / p^2 through p^6; the next term is below 1e-16 here.
    c = T(1.0 / 12) + p2 * (T(1.0 / 720) + p2 * (T(1.0 / 30240) + p2 * T(1.0 / 1209600)));
  } else {
    const T p = sqrt(p2);
    const T h = p / T(2);
    c = (T(1) - h * cos(h) / sin(h)) / p2;
  }
  const Vec3T<T> pu = phi.cross(u);
  return u + T(0.5) * pu + c * phi.cross(pu);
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
