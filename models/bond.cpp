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
template <class T>
struct BondEval {
  T energy;
  Eigen::Matrix<T, 12, 1> gradient;
  Vec3T<T> psi_p;
};

/// Q0 of a Bond or of BondLanes on the scalar T.
template <class T>
QuatT<T> reference_rotation(const Bond& b) {
  return QuatT<T>::from(b.Q0);
}
template <class T>
const QuatT<Lanes>& reference_rotation(const BondLanes& b) {
  return b.Q0;
}

/// R_i^T R_j Q0^T, whose log is psi.
template <class T, class B>
QuatT<T> relative_rotation(const B& b, const QuatT<T>& qi, const QuatT<T>& qj) {
  return qi.conj() * qj * reference_rotation<T>(b).conj();
}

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

/// return_map of elastic bonds: psi_p = psi_p,old, no dissipation.
Vec3T<Lanes> return_map(const BondLanes&, const Vec3T<Lanes>&, const Vec3T<Lanes>& p_old, Lanes* dissipation) {
  *dissipation = Lanes(0.0);
  return p_old;
}

/// Geometry of the axial and shear part: d = x_j - x_i, r = |d|, n = d/r, a_i, a_j and
/// w = n - (a_i + a_j)/2 (file comment).
template <class T>
struct StretchShear {
  T r, inv_r;
  Vec3T<T> n, ai, aj, w;
};

template <class T, class B>
StretchShear<T> stretch_shear_geometry(const B& b, const Vec3T<T>& xi, const QuatT<T>& qi, const Vec3T<T>& xj,
                                       const QuatT<T>& qj) {
  using std::sqrt;
  StretchShear<T> g;
  const Vec3T<T> d = xj - xi;
  g.r = sqrt(squared_norm(d));
  g.inv_r = T(1) / g.r;
  g.n = d * g.inv_r;
  const T inv_r0 = T(1) / T(b.r0);
  g.ai = qi.rotate(b.b_i.template cast<T>()) * inv_r0;
  g.aj = qj.rotate(b.b_j.template cast<T>()) * -inv_r0;
  g.w = g.n - T(0.5) * (g.ai + g.aj);
  return g;
}

/// Axial and shear part on [x_i, theta_i, x_j, theta_j]: energy 1/2 k_r (r - r0)^2 +
/// 1/2 k_s r0^2 |w|^2 and its gradient (12).
template <class T, class B>
PartEval<T, 12> stretch_shear(const B& b, const StretchShear<T>& g) {
  PartEval<T, 12> out;
  const T r0(b.r0), ks_r02 = T(b.k_s) * r0 * r0;
  const Vec3T<T> gxj = T(b.k_r) * (g.r - r0) * g.n + (ks_r02 * g.inv_r) * (g.w - g.n * dot(g.n, g.w));
  out.energy = T(0.5) * T(b.k_r) * (g.r - r0) * (g.r - r0) + T(0.5) * ks_r02 * squared_norm(g.w);
  out.gradient << -gxj, -T(0.5) * ks_r02 * g.ai.cross(g.w), gxj, -T(0.5) * ks_r02 * g.aj.cross(g.w);
  return out;
}

/// Hessian of the axial and shear part (12 x 12). With K = k_s r0^2, P = I - n n^T and the
/// Jacobians dw/dd = P/r, dw/dtheta_i = [a_i]x / 2, dw/dtheta_j = [a_j]x / 2 (left
/// perturbations, a <- exp([theta]x) a), H = K J^T J + K sum_k w_k d^2 w_k + the axial part,
/// where in w . d^2 w: d^2 n [w] = -((n.w) P + n (Pw)^T + (Pw) n^T) / r^2 over d, and
/// -(1/2) d^2 (w . a) = -(1/2) ((w a^T + a w^T)/2 - (w.a) I) over the theta of a = a_i, a_j.
Mat12 stretch_shear_hessian(const Bond& b, const StretchShear<double>& g) {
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

template <class T, class B, class P>
BendTwistEval<T> bend_twist(const B& b, const QuatT<T>& qi, const QuatT<T>& rel, const P& p_old) {
  BendTwistEval<T> out;
  const Vec3T<T> psi = log_map(rel);
  T dissipation;
  out.psi_p = return_map(b, psi, p_old, &dissipation);
  const Vec3T<T> pe = psi - out.psi_p;
  const Vec3T<T> e1 = b.e1.template cast<T>(), e2 = b.e2.template cast<T>(), t = b.t.template cast<T>();
  const T c1 = dot(pe, e1), c2 = dot(pe, e2), ct = dot(pe, t);
  const Vec3T<T> m = T(b.k_b1) * c1 * e1 + T(b.k_b2) * c2 * e2 + T(b.k_t) * ct * t;
  const Vec3T<T> moment = qi.rotate(left_jacobian_inverse_transpose_apply(psi, m));
  out.energy = T(0.5) * (T(b.k_b1) * c1 * c1 + T(b.k_b2) * c2 * c2 + T(b.k_t) * ct * ct) + dissipation;
  out.gradient << -moment, moment;
  return out;
}

/// The whole bond on the scalar T (double, or Lanes for BondLanes), rel its relative rotation.
template <class T, class B, class P>
BondEval<T> evaluate(const B& b, const Vec3T<T>& xi, const QuatT<T>& qi, const Vec3T<T>& xj, const QuatT<T>& qj,
                     const QuatT<T>& rel, const P& p_old) {
  const PartEval<T, 12> ss = stretch_shear(b, stretch_shear_geometry(b, xi, qi, xj, qj));
  const BendTwistEval<T> bt = bend_twist(b, qi, rel, p_old);
  BondEval<T> out{ss.energy + bt.energy, ss.gradient, bt.psi_p};
  out.gradient.template segment<3>(3) += bt.gradient.template head<3>();
  out.gradient.template segment<3>(9) += bt.gradient.template tail<3>();
  return out;
}

BondEval<double> evaluate(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                          const Vec3& p_old) {
  const QuatT<double> qti = QuatT<double>::from(qi), qtj = QuatT<double>::from(qj);
  return evaluate(b, xi, qti, xj, qtj, relative_rotation(b, qti, qtj), p_old);
}

}  // namespace

double bond_axial_force(const Bond& b, const Vec3& xi, const Vec3& xj) { return b.k_r * ((xj - xi).norm() - b.r0); }

Vec3 bond_rotation(const Bond& b, const Quat& qi, const Quat& qj) {
  return log_map(relative_rotation(b, QuatT<double>::from(qi), QuatT<double>::from(qj)));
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
  const BondEval<double> e = evaluate(b, xi, qi, xj, qj, psi_p_old);
  if (psi_p_new) *psi_p_new = e.psi_p;
  return e.gradient;
}

Mat12 bond_hessian(const Bond& b, const Vec3& xi, const Quat& qi, const Vec3& xj, const Quat& qj,
                   const Vec3& psi_p_old) {
  // Axial and shear in closed form; bending and twist (the log map and the plastic return
  // mapping) by dual numbers over the 6 rotation dofs it depends on.
  Mat12 h = stretch_shear_hessian(
      b, stretch_shear_geometry(b, xi, QuatT<double>::from(qi), xj, QuatT<double>::from(qj)));
  const Vec3 x[2] = {xi, xj};
  const Quat q[2] = {qi, qj};
  const Eigen::Matrix<double, 6, 6> hr = hessian_by_dual<2, true>(
      x, q, [&](const auto*, const auto* qs) { return bend_twist(b, qs[0], relative_rotation(b, qs[0], qs[1]), psi_p_old).gradient; });
  for (int s = 0; s < 2; ++s)
    for (int t = 0; t < 2; ++t) h.block<3, 3>(6 * s + 3, 6 * t + 3) += hr.block<3, 3>(3 * s, 3 * t);
  return h;
}

std::optional<BondLanes> bond_lanes(const Bond* bonds) {
  BondLanes out;
  for (int l = 0; l < kLanes; ++l) {
    const Bond& b = bonds[l];
    if (std::isfinite(b.yield_moment)) return std::nullopt;
    out.i[l] = b.i;
    out.j[l] = b.j;
    const double scalars[] = {b.r0, b.k_r, b.k_s, b.k_b1, b.k_b2, b.k_t};
    Lanes* fields[] = {&out.r0, &out.k_r, &out.k_s, &out.k_b1, &out.k_b2, &out.k_t};
    for (int f = 0; f < 6; ++f) fields[f]->set(l, scalars[f]);
    const Vec3* vectors[] = {&b.b_i, &b.b_j, &b.e1, &b.e2, &b.t};
    Vec3T<Lanes>* lanes[] = {&out.b_i, &out.b_j, &out.e1, &out.e2, &out.t};
    for (int f = 0; f < 5; ++f)
      for (int a = 0; a < 3; ++a) (*lanes[f])[a].set(l, (*vectors[f])[a]);
    out.Q0.w.set(l, b.Q0.w());
    for (int a = 0; a < 3; ++a) out.Q0.v[a].set(l, b.Q0.vec()[a]);
  }
  return out;
}

__attribute__((target_clones("avx512f", "avx2", "default"))) TANGLE_FLATTEN bool bond_gradients(const BondLanes& b, const Vec3* x, const Quat* q, const Vec3* psi_p, Vec12* g) {
  Vec3T<Lanes> xi, xj, p;
  QuatT<Lanes> qi, qj;
  for (int l = 0; l < kLanes; ++l) {
    const Quat &qil = q[b.i[l]], &qjl = q[b.j[l]];
    qi.w.set(l, qil.w());
    qj.w.set(l, qjl.w());
    for (int a = 0; a < 3; ++a) {
      xi[a].set(l, x[b.i[l]][a]);
      xj[a].set(l, x[b.j[l]][a]);
      qi.v[a].set(l, qil.vec()[a]);
      qj.v[a].set(l, qjl.vec()[a]);
      p[a].set(l, psi_p[l][a]);
    }
  }
  const QuatT<Lanes> rel = relative_rotation(b, qi, qj);
  const Lanes s2 = squared_norm(rel.v);
  for (int l = 0; l < kLanes; ++l)
    if (!(rel.w[l] > 0 && in_log_series(rel.w[l], s2[l]))) return false;
  const BondEval<Lanes> e = evaluate(b, xi, qi, xj, qj, rel, p);
  for (int l = 0; l < kLanes; ++l) g[l] = lane(e.gradient, l);
  return true;
}

}  // namespace tangle
