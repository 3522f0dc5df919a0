#include "models/bond.hpp"

#include <cmath>

#include "models/stencil.hpp"
#include "src/core/errors.hpp"

namespace tangle {
namespace {

/// Energy and gradient of a part of the bond energy on scalar T, over N dofs.
template <class T, int N>
struct PartEval {
  T energy;
  Eigen::Matrix<T, N, 1> gradient;
};

/// Energy, gradient [x_i, theta_i, x_j, theta_j] and return-mapped plastic rotation of one bond.
struct BondEval {
  double energy;
  Vec12 gradient;
  Vec3 psi_p;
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

/// Geometry of the axial and shear part: d = x_j - x_i, r = |d|, n = d/r, a_i, a_j and
/// w = n - (a_i + a_j)/2 (file comment).
struct StretchShear {
  double r, inv_r;
  Vec3 n, ai, aj, w;
};

StretchShear stretch_shear_geometry(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj) {
  StretchShear g;
  const Vec3 d = xj - xi;
  g.r = d.norm();
  g.inv_r = 1 / g.r;
  g.n = d * g.inv_r;
  const double inv_r0 = 1 / b.r0;
  g.ai = (qi * b.b_i) * inv_r0;
  g.aj = (qj * b.b_j) * -inv_r0;
  g.w = g.n - 0.5 * (g.ai + g.aj);
  return g;
}

/// Axial and shear part on [x_i, theta_i, x_j, theta_j]: energy 1/2 k_r (r - r0)^2 +
/// 1/2 k_s r0^2 |w|^2 and its gradient (12).
PartEval<double, 12> stretch_shear(const Bond& b, const StretchShear& g) {
  PartEval<double, 12> out;
  const double ks_r02 = b.k_s * b.r0 * b.r0;
  const Vec3 gxj = b.k_r * (g.r - b.r0) * g.n + (ks_r02 * g.inv_r) * (g.w - g.n * g.n.dot(g.w));
  out.energy = 0.5 * b.k_r * (g.r - b.r0) * (g.r - b.r0) + 0.5 * ks_r02 * g.w.squaredNorm();
  out.gradient << -gxj, -0.5 * ks_r02 * g.ai.cross(g.w), gxj, -0.5 * ks_r02 * g.aj.cross(g.w);
  return out;
}

/// Hessian of the axial and shear part (12 x 12). With K = k_s r0^2, P = I - n n^T and the
/// Jacobians dw/dd = P/r, dw/dtheta_i = [a_i]x / 2, dw/dtheta_j = [a_j]x / 2 (left
/// perturbations, a <- exp([theta]x) a), H = K J^T J + K sum_k w_k d^2 w_k + the axial part,
/// where in w . d^2 w: d^2 n [w] = -((n.w) P + n (Pw)^T + (Pw) n^T) / r^2 over d, and
/// -(1/2) d^2 (w . a) = -(1/2) ((w a^T + a w^T)/2 - (w.a) I) over the theta of a = a_i, a_j.
Mat12 stretch_shear_hessian(const Bond& b, const StretchShear& g) {
  const double ks_r02 = b.k_s * b.r0 * b.r0;
  const Mat3 P = Mat3::Identity() - g.n * g.n.transpose();
  const Vec3 pw = P * g.w;
  const Mat3 C = P / g.r;
  const Mat3 Bi = 0.5 * skew(g.ai), Bj = 0.5 * skew(g.aj);
  const Mat3 hdd = b.k_r * g.n * g.n.transpose() + b.k_r * (g.r - b.r0) / g.r * P +
                   ks_r02 * (C * C - (g.n.dot(g.w) * P + g.n * pw.transpose() + pw * g.n.transpose()) / (g.r * g.r));
  auto rotation_block = [&](const Mat3& B, const Vec3& a) {
    return ks_r02 * (B.transpose() * B - 0.5 * (0.5 * (g.w * a.transpose() + a * g.w.transpose()) - g.w.dot(a) * Mat3::Identity()));
  };
  const Mat3 hdi = ks_r02 * C * Bi, hdj = ks_r02 * C * Bj;
  Mat12 h;
  h.block<3, 3>(0, 0) = hdd;
  h.block<3, 3>(0, 3) = -hdi;
  h.block<3, 3>(0, 6) = -hdd;
  h.block<3, 3>(0, 9) = -hdj;
  h.block<3, 3>(3, 3) = rotation_block(Bi, g.ai);
  h.block<3, 3>(3, 6) = hdi.transpose();
  h.block<3, 3>(3, 9) = ks_r02 * Bi.transpose() * Bj;
  h.block<3, 3>(6, 6) = hdd;
  h.block<3, 3>(6, 9) = hdj;
  h.block<3, 3>(9, 9) = rotation_block(Bj, g.aj);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < r; ++c) h.block<3, 3>(3 * r, 3 * c) = h.block<3, 3>(3 * c, 3 * r).transpose();
  return h;
}

/// Bending and twist part on [theta_i, theta_j]: energy 1/2 (psi - psi_p)^T K (psi - psi_p)
/// plus the plastic dissipation, its gradient (6: the moment on i and j) and psi_p.
template <class T>
struct BendTwistEval : PartEval<T, 6> {
  Vec3T<T> psi_p;
};

template <class T>
BendTwistEval<T> bend_twist(const Bond& b, const QuatT<T>& qi, const QuatT<T>& qj, const Vec3& p_old) {
  BendTwistEval<T> out;
  const QuatT<T> rel = qi.conj() * qj * QuatT<T>::from(b.Q0).conj();
  const Vec3T<T> psi = log_map(rel);
  T dissipation;
  out.psi_p = return_map(b, psi, p_old, &dissipation);
  const Vec3T<T> pe = psi - out.psi_p;
  const T c1 = pe.dot(b.e1.cast<T>()), c2 = pe.dot(b.e2.cast<T>()), ct = pe.dot(b.t.cast<T>());
  const Vec3T<T> m = T(b.k_b1) * c1 * b.e1.cast<T>() + T(b.k_b2) * c2 * b.e2.cast<T>() +
                     T(b.k_t) * ct * b.t.cast<T>();
  const Vec3T<T> moment = qi.rotate(left_jacobian_inverse_transpose_apply(psi, m));
  out.energy = T(0.5) * (T(b.k_b1) * c1 * c1 + T(b.k_b2) * c2 * c2 + T(b.k_t) * ct * ct) + dissipation;
  out.gradient << -moment, moment;
  return out;
}

BondEval evaluate(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj, const Vec3& p_old) {
  const QuatT<double> qti = QuatT<double>::from(qi), qtj = QuatT<double>::from(qj);
  const PartEval<double, 12> ss = stretch_shear(b, stretch_shear_geometry(b, xi, qi, xj, qj));
  const BendTwistEval<double> bt = bend_twist<double>(b, qti, qtj, p_old);
  BondEval out{ss.energy + bt.energy, ss.gradient, bt.psi_p};
  out.gradient.segment<3>(3) += bt.gradient.head<3>();
  out.gradient.segment<3>(9) += bt.gradient.tail<3>();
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
  return evaluate(b, xi, qi, xj, qj, psi_p_old).energy;
}

TANGLE_FLATTEN Vec12 bond_gradient(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj,
                                   const Quat& qj, const Vec3& psi_p_old, Vec3* psi_p_new) {
  const BondEval e = evaluate(b, xi, qi, xj, qj, psi_p_old);
  if (psi_p_new) *psi_p_new = e.psi_p;
  return e.gradient;
}

Mat12 bond_hessian(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                   const Vec3& psi_p_old) {
  // Axial and shear in closed form; bending and twist (the log map and the plastic return
  // mapping) by dual numbers over the 6 rotation dofs it depends on.
  Mat12 h = stretch_shear_hessian(b, stretch_shear_geometry(b, xi, qi, xj, qj));
  const Vec3 x[2] = {xi, xj};
  const Quat q[2] = {qi, qj};
  const Eigen::Matrix<double, 6, 6> hr = hessian_by_dual<2, true>(
      x, q, [&](const auto*, const auto* qs) { return bend_twist(b, qs[0], qs[1], psi_p_old).gradient; });
  for (int s = 0; s < 2; ++s)
    for (int t = 0; t < 2; ++t) h.block<3, 3>(6 * s + 3, 6 * t + 3) += hr.block<3, 3>(3 * s, 3 * t);
  return h;
}

}  // namespace tangle
