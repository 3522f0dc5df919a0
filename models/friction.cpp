#include "models/friction.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "models/stencil.hpp"

namespace tangle {
namespace {

/// Contact-point arms and trial spring of the quasi-static law on scalar T.
template <class T>
struct QsKinematics {
  Vec3T<T> xi, rho_a, rho_b;  // xi = P(n_s) (xi_0 + du)
};

template <class T>
QsKinematics<T> qs_kinematics(const FrictionIncrement& f, const Vec3T<T>& xa, const QuatT<T>& qa,
                              const Vec3T<T>& xb, const QuatT<T>& qb) {
  QsKinematics<T> k;
  k.rho_a = qa.rotate(f.anchor.c_a.cast<T>());
  k.rho_b = qb.rotate(f.anchor.c_b.cast<T>());
  const Vec3T<T> du = (xb + k.rho_b - f.anchor.pb_start.cast<T>()) - (xa + k.rho_a - f.anchor.pa_start.cast<T>());
  const Vec3T<T> v = f.xi0.cast<T>() + du;
  const Vec3T<T> ns = f.anchor.n_start.cast<T>();
  k.xi = v - ns * ns.dot(v);
  return k;
}

/// Magnitude of d psi / d xi at |xi| = s [N]: k_t s (stick), mu F_n (slip); with a band
/// h = smoothing xi_c, k_t (s - (s - xi_c + h)^2 / (4 h)) for |s - xi_c| < h (C2 potential).
template <class T>
T huber_magnitude(const FrictionLaw& law, double Fn, const T& s) {
  const double xc = law.mu * Fn / law.k_t, h = law.smoothing * xc;
  if (s <= T(xc - h)) return T(law.k_t) * s;
  if (s >= T(xc + h)) return T(law.mu * Fn);
  const T a = s - T(xc - h);
  return T(law.k_t) * (s - a * a / T(4 * h));
}

/// d psi / d xi = huber_magnitude(|xi|) xi / |xi| [N].
template <class T>
Vec3T<T> huber_force(const FrictionIncrement& f, const Vec3T<T>& xi) {
  using std::sqrt;
  const double xc = f.law.mu * f.Fn / f.law.k_t, h = f.law.smoothing * xc;
  const T s2 = xi.squaredNorm();
  if (s2 <= T((xc - h) * (xc - h))) return T(f.law.k_t) * xi;
  const T s = sqrt(s2);
  return (huber_magnitude(f.law, f.Fn, s) / s) * xi;
}

/// Gradient of psi(xi(state)): with f = d psi/d xi (in the start plane, f . n_s = 0),
/// d psi = f . (dp_b - dp_a), dp = dx + dtheta x rho.
template <class T>
Eigen::Matrix<T, 12, 1> qs_gradient(const FrictionIncrement& f, const Vec3T<T>& xa, const QuatT<T>& qa,
                                    const Vec3T<T>& xb, const QuatT<T>& qb) {
  const QsKinematics<T> k = qs_kinematics(f, xa, qa, xb, qb);
  const Vec3T<T> force = huber_force(f, k.xi);
  Eigen::Matrix<T, 12, 1> g;
  g << -force, -k.rho_a.cross(force), force, k.rho_b.cross(force);
  return g;
}

/// v turned by the minimal rotation taking the unit vector `from` to `to` (v unchanged when they
/// are opposite).
Vec3 minimal_rotation(const Vec3& v, const Vec3& from, const Vec3& to) {
  const Vec3 k = from.cross(to);
  const double c = from.dot(to);
  return c > -1 + 1e-12 ? Vec3(c * v + k.cross(v) + k * (k.dot(v) / (1 + c))) : v;
}

QsKinematics<double> qs_kinematics_d(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                                     const Quat& qb) {
  return qs_kinematics<double>(f, xa, QuatT<double>::from(qa), xb, QuatT<double>::from(qb));
}

}  // namespace

Vec3 friction_update(const FrictionLaw& law, const Vec3& xi, const Vec3& n_old, const Vec3& n_new,
                     const Vec3& du_t, double Fn) {
  Vec3 s = minimal_rotation(xi, n_old, n_new);
  s -= n_new * n_new.dot(s);
  s += du_t;
  const double cap = law.mu * Fn;
  const double ft = law.k_t * s.norm();
  if (ft > cap) s *= cap / ft;
  return s;
}

Vec3 friction_slip_increment(const Vec3& xa, const Vec3& va, const Vec3& wa, double ra, const Vec3& xb,
                             const Vec3& vb, const Vec3& wb, double rb, double dt) {
  const Vec3 d = xb - xa;
  const double r = d.norm();
  const Vec3 n = d / r;
  const double half_overlap = 0.5 * (ra + rb - r);
  const Vec3 rho_a = (ra - half_overlap) * n, rho_b = -(rb - half_overlap) * n;
  const Vec3 vrel = (vb + wb.cross(rho_b)) - (va + wa.cross(rho_a));
  return (vrel - n * n.dot(vrel)) * dt;
}

Vec12 friction_loads(const FrictionLaw& law, const Vec3& xi, const Vec3& xa, double ra, const Vec3& xb,
                     double rb) {
  const Vec3 d = xb - xa;
  const double r = d.norm();
  const Vec3 n = d / r;
  const double half_overlap = 0.5 * (ra + rb - r);
  const Vec3 fa = law.k_t * xi;
  Vec12 out;
  out << fa, ((ra - half_overlap) * n).cross(fa), -fa, ((rb - half_overlap) * n).cross(fa);
  return out;
}

FrictionAnchor friction_anchor(const Vec3& xa, const Quat& qa, double ra, const Vec3& xb, const Quat& qb,
                               double rb) {
  const Vec3 d = xb - xa;
  const double r = d.norm();
  const Vec3 n = d / r;
  const double half_overlap = 0.5 * std::max(ra + rb - r, 0.0);
  FrictionAnchor a;
  const Vec3 rho_a = (ra - half_overlap) * n, rho_b = -(rb - half_overlap) * n;
  a.c_a = qa.conjugate() * rho_a;
  a.c_b = qb.conjugate() * rho_b;
  a.pa_start = xa + rho_a;
  a.pb_start = xb + rho_b;
  a.n_start = n;
  return a;
}

FrictionAnchor friction_anchor_at(const Vec3& p, const Vec3& n, const Vec3& xa, const Quat& qa, const Vec3& xb,
                                  const Quat& qb) {
  FrictionAnchor a;
  a.c_a = qa.conjugate() * (p - xa);
  a.c_b = qb.conjugate() * (p - xb);
  a.pa_start = p;
  a.pb_start = p;
  a.n_start = n;
  return a;
}

Vec3 friction_qs_spring(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                        const Quat& qb) {
  return qs_kinematics_d(f, xa, qa, xb, qb).xi;
}

bool friction_qs_slipping(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                          const Quat& qb) {
  return f.law.k_t * friction_qs_spring(f, xa, qa, xb, qb).norm() > f.law.mu * f.Fn;
}

Vec3 friction_qs_committed(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                           const Quat& qb) {
  const Vec3 spring = friction_qs_spring(f, xa, qa, xb, qb);
  const double s = spring.norm(), elastic = huber_magnitude(f.law, f.Fn, s) / f.law.k_t;
  const Vec3 xi = s > elastic ? Vec3(spring * (elastic / s)) : spring;
  // Carried into the current tangent plane by the minimal rotation n_s -> n (length kept).
  const Vec3 d = f.normal_projector * (xb - xa);
  return minimal_rotation(xi, f.anchor.n_start, d / d.norm());
}

double friction_qs_energy(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                          const Quat& qb) {
  const double s = friction_qs_spring(f, xa, qa, xb, qb).norm();
  const double kt = f.law.k_t, xc = f.law.mu * f.Fn / kt, h = f.law.smoothing * xc;
  if (s <= xc - h) return 0.5 * kt * s * s;
  if (s >= xc + h) return kt * xc * (s - 0.5 * xc) - kt * h * h / 6;
  const double a = s - (xc - h);
  return 0.5 * kt * s * s - kt * a * a * a / (12 * h);
}

Vec12 friction_qs_gradient(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                           const Quat& qb) {
  return qs_gradient<double>(f, xa, QuatT<double>::from(qa), xb, QuatT<double>::from(qb));
}

Mat12 friction_qs_hessian(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                          const Quat& qb) {
  const Vec3 x[2] = {xa, xb};
  const Quat q[2] = {qa, qb};
  return hessian_by_dual<2>(x, q, [&](const auto* xs, const auto* qs) {
    return qs_gradient(f, xs[0], qs[0], xs[1], qs[1]);
  });
}

// ---- a sphere on a prescribed boundary ---------------------------------------------------

Vec3 friction_boundary_slip(const BoundaryContact& c, const Vec3& v, const Vec3& w, double r, double dt) {
  const Vec3 rho = -(r - 0.5 * c.delta) * c.n;
  const Vec3 vrel = v + w.cross(rho) - c.velocity;
  return (vrel - c.n * c.n.dot(vrel)) * dt;
}

Vec6 friction_boundary_loads(const FrictionLaw& law, const Vec3& xi, const BoundaryContact& c, double r) {
  const Vec3 f = -law.k_t * xi;
  Vec6 out;
  out << f, (-(r - 0.5 * c.delta) * c.n).cross(f);
  return out;
}

FrictionIncrement friction_boundary_increment(const FrictionLaw& law, const BoundaryContact& start, const Vec3& xs,
                                              const Quat& qs, double r, const Vec3& xi0, double Fn) {
  FrictionIncrement f;
  f.law = law;
  f.xi0 = xi0;
  f.Fn = Fn;
  f.normal_projector = start.projector;
  const Vec3 p = xs - (r - 0.5 * std::max(start.delta, 0.0)) * start.n;
  f.anchor = friction_anchor_at(p, start.n, start.origin, Quat::Identity(), xs, qs);
  return f;
}

double friction_boundary_energy(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q) {
  return friction_qs_energy(f, origin, Quat::Identity(), x, q);
}

Vec6 friction_boundary_gradient(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q) {
  return friction_qs_gradient(f, origin, Quat::Identity(), x, q).tail<6>();
}

Mat6 friction_boundary_hessian(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q) {
  return hessian_by_dual<1>(&x, &q, [&](const auto* xs, const auto* qs) {
    using J = std::decay_t<decltype(xs[0][0])>;
    const Vec3T<J> xa = origin.cast<J>();
    const QuatT<J> qa{J(1.0), Vec3T<J>::Zero()};
    return Eigen::Matrix<J, 6, 1>(qs_gradient(f, xa, qa, xs[0], qs[0]).template tail<6>());
  });
}

Vec3 friction_boundary_committed(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q) {
  return friction_qs_committed(f, origin, Quat::Identity(), x, q);
}

}  // namespace tangle
