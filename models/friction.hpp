#pragma once
// Tangential friction of a sphere-sphere contact (docs/design.md §3.2), and of a sphere on a wall or rod
// (below): linear spring k_t [N/m] with a Coulomb cap mu F_n, in two forms sharing
// k_t = tangential_ratio K_n and mu.
//
// Conventions: n = (x_b - x_a)/|x_b - x_a|; the contact point lies at distance
// r' = r - delta/2 from each centre along n, rho_a = r'_a n, rho_b = -r'_b n. The spring xi
// (world frame, tangent plane) is the tangential displacement of b's contact point relative
// to a's; the spring force on b is F_b = -k_t xi, on a F_a = +k_t xi, applied at the contact
// point (torques rho_a x F_a, rho_b x F_b).
//
// (a) Explicit law (history): each step xi is rotated with the contact frame (n_old -> n_new),
//     incremented by du_t = P(n) [(v_b + w_b x rho_b) - (v_a + w_a x rho_a)] dt,
//     P(n) = I - n n^T, and shortened to |xi| = mu F_n / k_t when k_t |xi| > mu F_n.
// (b) Quasi-static law (Huber incremental potential, F_n lagged): with body-frame anchors of
//     the contact points fixed at the increment start, c_a = R_a,s^T rho_a,s (likewise b),
//     p_a = x_a + R_a c_a, du = (p_b - p_b,s) - (p_a - p_a,s), and the committed spring xi_0
//     (tangent to the start's normal n_s),
//     xi = P(n_s) (xi_0 + du)    (in the start's tangent plane: xi_0 + du_t),
//     xi_c = mu F_n / k_t,
//     psi(xi) = 1/2 k_t |xi|^2 if |xi| <= xi_c, else mu F_n (|xi| - xi_c/2)   [J];
//     d psi/d xi = k_t xi (stick) or mu F_n xi/|xi| (slip) is the return-mapped force, and the
//     Hessian in xi, k_t I or mu F_n/|xi| (I - xi^ xi^T), is PSD. Stencil dofs
//     [x_a, theta_a, x_b, theta_b].
//     Smoothing (law.smoothing = eps, h = eps xi_c): over |s - xi_c| < h, s = |xi|, the force
//     magnitude is k_t (s - (s - xi_c + h)^2 / (4 h)), which meets k_t s and mu F_n with equal
//     slopes, so psi is C2 (its Hessian continuous); psi = 1/2 k_t s^2 - k_t (s - xi_c + h)^3 /
//     (12 h) in the band and mu F_n (s - xi_c/2) - k_t h^2/6 beyond. The force never exceeds
//     mu F_n and equals it from xi_c + h on. The committed spring is the elastic part, force /
//     k_t (shortened to xi_c beyond the band): the next increment starts inside the band, stiff
//     both ways (shortened to xi_c + h instead, a sliding contact would start with no stiffness
//     along the slide either way, and a sliding body be floppy); its force then starts up to
//     h/4 k_t below the last one. At eps = 0 the kink of the bare potential lets a contact at
//     the cap flip stick/slip from one lag to the next. The committed spring is then turned
//     into the current tangent plane by the minimal rotation n_s -> n (length kept, as in (a)),
//     n = A d / |A d|, d = x_b - x_a, with a symmetric projector A fixed over the increment
//     (FrictionIncrement::normal_projector): A = I for two spheres; for a sphere (b) on a
//     boundary (a, see below) A = m m^T (plane of normal m through x_a) or A = P_h =
//     I - e_z e_z^T (vertical axis through x_a); for the plane n = m needs the centre on the
//     free side, (x_b - x_a).m > 0.
//     With f = d psi/d xi (in the start plane), d psi = f . (dp_b - dp_a), dp = dx + dtheta x rho:
//     the force is the spring's, applied at the contact points, with nothing from the normal.
//     The trial spring is taken in the start's tangent plane: in the current plane the turning
//     projection would add a force proportional to the overlap's growth over the increment,
//     a bias at every increment (docs/design.md §3.2 b); the start plane only tilts f off the
//     current one by the normal's turn over the increment, O(d theta).
//
// Boundaries (walls, rods; docs/design.md §3.3). The boundary is body a, a rigid body translating at
// its prescribed velocity without rotating: reference point x_a (moving with it, e.g. the
// wall's `point`, the rod's axis point at z = 0), orientation I, normal given by A. The
// sphere (radius r, overlap delta) is body b with arm rho_b = -(r - delta/2) n, so the
// contact point is p = x_b - (r - delta/2) n. Same k_t, mu, and the same two laws:
//   explicit: du_t = P(n) [(v_b + w_b x rho_b) - v_boundary] dt into friction_update();
//             F_b = -k_t xi, tau_b = rho_b x F_b;
//   quasi-static: the anchors of the increment start put c_a = p_s - x_a,s (world frame),
//             so p_a - p_a,s = x_a - x_a,s is the boundary's own displacement; the potential
//             is friction_qs_energy() with (x_a, I) the boundary's current reference point.
#include "models/contact_normal.hpp"  // Mat6
#include "src/core/types.hpp"

namespace tangle {

struct FrictionLaw {
  double k_t = 0;  ///< tangential stiffness [N/m]
  double mu = 0;   ///< Coulomb coefficient [-]
  /// Quasi-static law only: half-width h / xi_c of the band |xi| in (xi_c - h, xi_c + h) over
  /// which the potential turns from the quadratic to the linear branch with a continuous
  /// Hessian (0: the Huber potential itself, C1) [-]; in [0, 1).
  double smoothing = 0;
};

// ---- (a) explicit law -------------------------------------------------------------------

/// New spring [m]: xi rotated by the minimal rotation n_old -> n_new, projected on the new
/// tangent plane, plus du_t, then shortened to mu F_n / k_t if k_t |xi| > mu F_n.
Vec3 friction_update(const FrictionLaw& law, const Vec3& xi, const Vec3& n_old, const Vec3& n_new,
                     const Vec3& du_t, double Fn);

/// Tangential relative displacement of the contact points over dt [m]:
/// P(n) [(v_b + w_b x rho_b) - (v_a + w_a x rho_a)] dt.
Vec3 friction_slip_increment(const Vec3& xa, const Vec3& va, const Vec3& wa, double ra, const Vec3& xb,
                             const Vec3& vb, const Vec3& wb, double rb, double dt);

/// Loads of the spring [F_a, tau_a, F_b, tau_b] [N, N m]: F_b = -k_t xi = -F_a,
/// tau = rho x F at the contact point.
Vec12 friction_loads(const FrictionLaw& law, const Vec3& xi, const Vec3& xa, double ra, const Vec3& xb,
                     double rb);

// ---- (b) quasi-static law ---------------------------------------------------------------

/// Contact-point anchors of an increment: body-frame c_a, c_b and world p_a,s, p_b,s [m].
struct FrictionAnchor {
  Vec3 c_a = Vec3::Zero(), c_b = Vec3::Zero();
  Vec3 pa_start = Vec3::Zero(), pb_start = Vec3::Zero();
  Vec3 n_start = Vec3::UnitZ();  ///< unit normal of the start's tangent plane, n_s
};

/// Anchors from the increment-start poses: rho_a,s = r'_a n_s with r' = r - max(delta_s, 0)/2.
FrictionAnchor friction_anchor(const Vec3& xa, const Quat& qa, double ra, const Vec3& xb, const Quat& qb,
                               double rb);
/// Anchors at a given contact point p [m] of the increment start: c_a = R_a,s^T (p - x_a,s),
/// c_b = R_b,s^T (p - x_b,s), p_a,s = p_b,s = p.
FrictionAnchor friction_anchor_at(const Vec3& p, const Vec3& n, const Vec3& xa, const Quat& qa, const Vec3& xb,
                                  const Quat& qb);

/// Everything the incremental friction potential of one contact holds fixed in an increment.
struct FrictionIncrement {
  FrictionLaw law;
  Vec3 xi0 = Vec3::Zero();  ///< committed spring at the increment start [m]
  double Fn = 0;            ///< lagged normal force [N]
  FrictionAnchor anchor;
  Mat3 normal_projector = Mat3::Identity();  ///< A of n = A d / |A d| (I for two spheres)
};

/// Trial spring xi = P(n_s)(xi_0 + du) [m], in the start's tangent plane.
Vec3 friction_qs_spring(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                        const Quat& qb);
/// True when |xi| > xi_c = mu F_n / k_t (sliding branch of the potential).
bool friction_qs_slipping(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                          const Quat& qb);
/// Spring to commit at the end of the increment [m]: xi shortened to its elastic part
/// |d psi/d xi| / k_t (to xi_c when slipping), turned into the current tangent plane.
Vec3 friction_qs_committed(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                           const Quat& qb);
/// Huber potential psi(xi) [J].
double friction_qs_energy(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                          const Quat& qb);
/// Gradient of psi [N, N m], layout [x_a, theta_a, x_b, theta_b].
Vec12 friction_qs_gradient(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                           const Quat& qb);
/// Hessian of psi (12 x 12, symmetric) [N/m, N, N m/rad].
Mat12 friction_qs_hessian(const FrictionIncrement& f, const Vec3& xa, const Quat& qa, const Vec3& xb,
                          const Quat& qb);

// ---- a sphere on a prescribed boundary ---------------------------------------------------

/// A boundary seen from one sphere (wall_contact(), rod_contact()).
struct BoundaryContact {
  Vec3 origin = Vec3::Zero();              ///< x_a, reference point moving with the boundary [m]
  Mat3 projector = Mat3::Identity();       ///< A: n = A (x - x_a) / |A (x - x_a)|
  Vec3 velocity = Vec3::Zero();            ///< prescribed velocity of the boundary [m/s]
  Vec3 n = Vec3::UnitZ();                  ///< unit normal, boundary -> sphere centre
  double delta = 0;                        ///< overlap [m] (<= 0: apart)
};

/// Explicit law: tangential slip of the sphere's contact point relative to the boundary's
/// material point over dt [m], P(n) [(v + w x rho) - v_boundary] dt, rho = -(r - delta/2) n.
Vec3 friction_boundary_slip(const BoundaryContact& c, const Vec3& v, const Vec3& w, double r, double dt);
/// Explicit law: loads of the spring on the sphere [F, tau] [N, N m], F = -k_t xi, tau = rho x F.
Vec6 friction_boundary_loads(const FrictionLaw& law, const Vec3& xi, const BoundaryContact& c, double r);

/// Quasi-static increment of a sphere-boundary contact from the increment start: `start` is
/// the boundary seen from the sphere's start pose (x_s, q_s); contact point
/// p_s = x_s - (r - max(delta_s, 0)/2) n_s. xi0 committed spring [m], Fn lagged force [N].
FrictionIncrement friction_boundary_increment(const FrictionLaw& law, const BoundaryContact& start, const Vec3& xs,
                                              const Quat& qs, double r, const Vec3& xi0, double Fn);
/// Huber potential [J] with the boundary's reference point now at `origin`, sphere at (x, q).
double friction_boundary_energy(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q);
/// Gradient in the sphere's dofs [dpsi/dx, dpsi/dtheta] [N, N m] (the boundary is prescribed).
Vec6 friction_boundary_gradient(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q);
/// Hessian in the sphere's dofs (6 x 6, symmetric) [N/m, N, N m/rad].
Mat6 friction_boundary_hessian(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q);
/// Spring to commit at the end of the increment [m] (friction_qs_committed()).
Vec3 friction_boundary_committed(const FrictionIncrement& f, const Vec3& origin, const Vec3& x, const Quat& q);

}  // namespace tangle
