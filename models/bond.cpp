#include "models/bond.hpp"

#include <cmath>

#include "models/stencil.hpp"
#include "src/core/errors.hpp"

namespace tangle {
namespace {

/// Energy, gradient and return-mapped plastic rotation of one bond on scalar T.
template <class T>
struct BondEval {
  T energy;
  Eigen::Matrix<T, 12, 1> gradient;
  Vec3T<T> psi_p;
};

/// Return mapping of the bending moment onto |m_b| <= M_y. Trial m_k = k_k (psi.e_k - p_k,old);
/// if yielding, m_k = m_k,tr / (1 + lambda k_k / M_y) with lambda >= 0 solving |m_b| = M_y
/// (Newton in double, then one Newton step on T for exact first derivatives);
/// psi_p = psi_p,old + lambda m_b / M_y; dissipation M_y |psi_p - psi_p,old| = lambda M_y.
template <class T>
Vec3T<T> return_map(const Bond& b, const Vec3T<T>& psi, const Vec3& p_old, T* dissipation) {
  *dissipation = T(0);
  const double my = b.yield_moment;
  if (!std::isfinite(my)) return p_old.cast<T>();
  const double k[2] = {b.k_b1, b.k_b2};
  const Vec3 e[2] = {b.e1, b.e2};
  T m_tr[2];
  for (int a = 0; a < 2; ++a) m_tr[a] = k[a] * (psi.dot(e[a].cast<T>()) - p_old.dot(e[a]));
  const double m0 = value_of(m_tr[0]), m1 = value_of(m_tr[1]);
  if (m0 * m0 + m1 * m1 <= my * my) return p_old.cast<T>();
  // g(lambda) = sum_k (m_k / (1 + lambda k_k / M_y))^2 - M_y^2, convex and decreasing.
  auto residual = [&](auto lambda, const auto* m, auto* slope) {
    using U = decltype(lambda);
    U g = U(-my * my), dg = U(0);
    for (int a = 0; a < 2; ++a) {
      const U den = U(1) + lambda * (k[a] / my);
      const U ma = m[a] / den;
      g += ma * ma;
      dg -= U(2) * ma * ma * (k[a] / my) / den;
    }
    *slope = dg;
    return g;
  };
  const double mv[2] = {m0, m1};
  double lambda = 0;
  for (int it = 0; it < 60; ++it) {
    double slope;
    const double g = residual(lambda, mv, &slope);
    const double step = g / slope;
    lambda -= step;
    if (std::abs(step) <= 1e-15 * (std::abs(lambda) + 1e-300)) break;
  }
  T slope_t;
  const T g_t = residual(T(lambda), m_tr, &slope_t);
  const T lambda_t = T(lambda) - g_t / slope_t;
  Vec3T<T> p = p_old.cast<T>();
  for (int a = 0; a < 2; ++a) {
    const T ma = m_tr[a] / (T(1) + lambda_t * (k[a] / my));
    p += (lambda_t * ma / my) * e[a].cast<T>();
  }
  *dissipation = lambda_t * my;
  return p;
}

template <class T>
BondEval<T> evaluate(const Bond& b, const Vec3T<T>& xi, const QuatT<T>& qi, const Vec3T<T>& xj,
                     const QuatT<T>& qj, const Vec3& p_old) {
  using std::sqrt;
  BondEval<T> out;
  const T r0 = T(b.r0);
  const Vec3T<T> d = xj - xi;
  const T r = sqrt(d.squaredNorm());
  const Vec3T<T> n = d / r;
  const Vec3T<T> ai = qi.rotate(b.b_i.cast<T>()) / r0;
  const Vec3T<T> aj = -qj.rotate(b.b_j.cast<T>()) / r0;
  const Vec3T<T> w = n - T(0.5) * (ai + aj);
  const T ks_r02 = T(b.k_s * b.r0 * b.r0);
  // axial and shear
  const Vec3T<T> gxj = T(b.k_r) * (r - r0) * n + ks_r02 * (w - n * n.dot(w)) / r;
  const Vec3T<T> gti = T(-0.5) * ks_r02 * ai.cross(w);
  const Vec3T<T> gtj = T(-0.5) * ks_r02 * aj.cross(w);
  // bending and twist
  const QuatT<T> rel = qi.conj() * qj * QuatT<T>::from(b.Q0).conj();
  const Vec3T<T> psi = log_map(rel);
  T dissipation;
  out.psi_p = return_map(b, psi, p_old, &dissipation);
  const Vec3T<T> pe = psi - out.psi_p;
  const T c1 = pe.dot(b.e1.cast<T>()), c2 = pe.dot(b.e2.cast<T>()), ct = pe.dot(b.t.cast<T>());
  const Vec3T<T> m = T(b.k_b1) * c1 * b.e1.cast<T>() + T(b.k_b2) * c2 * b.e2.cast<T>() +
                     T(b.k_t) * ct * b.t.cast<T>();
  const Vec3T<T> moment = qi.rotate(left_jacobian_inverse_transpose_apply(psi, m));
  out.energy = T(0.5 * b.k_r) * (r - r0) * (r - r0) + T(0.5) * ks_r02 * w.squaredNorm() +
               T(0.5) * (T(b.k_b1) * c1 * c1 + T(b.k_b2) * c2 * c2 + T(b.k_t) * ct * ct) +
               dissipation;
  out.gradient << -gxj, gti - moment, gxj, gtj + moment;
  return out;
}

}  // namespace

double bond_axial_force(const Bond& b, const Vec3& xi, const Vec3& xj) { return b.k_r * ((xj - xi).norm() - b.r0); }

Vec3 bond_rotation(const Bond& b, const Quat& qi, const Quat& qj) {
  return log_map(QuatT<double>::from(qi).conj() * QuatT<double>::from(qj) *
                 QuatT<double>::from(b.Q0).conj());
}

Vec3 bond_plastic_rotation(const Bond& b, const Quat& qi, const Quat& qj, const Vec3& psi_p_old) {
  double dissipation;
  return return_map<double>(b, bond_rotation(b, qi, qj), psi_p_old, &dissipation);
}

double bond_energy(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                   const Vec3& psi_p_old) {
  return evaluate<double>(b, xi, QuatT<double>::from(qi), xj, QuatT<double>::from(qj), psi_p_old)
      .energy;
}

Vec12 bond_gradient(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                    const Vec3& psi_p_old, Vec3* psi_p_new) {
  const BondEval<double> e =
      evaluate<double>(b, xi, QuatT<double>::from(qi), xj, QuatT<double>::from(qj), psi_p_old);
  if (psi_p_new) *psi_p_new = e.psi_p;
  return e.gradient;
}

Mat12 bond_hessian(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                   const Vec3& psi_p_old) {
  const Vec3 x[2] = {xi, xj};
  const Quat q[2] = {qi, qj};
  return hessian_by_dual<2>(x, q, [&](const auto* xs, const auto* qs) {
    return evaluate(b, xs[0], qs[0], xs[1], qs[1], psi_p_old).gradient;
  });
}

}  // namespace tangle
