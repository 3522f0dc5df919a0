#pragma once
// Analytic benchmarks (docs/design.md §7): small problems with a closed-form answer, computed by the
// model and a solution path and compared with that answer. The tests of the model and of the
// solvers assert these same results (tests/models/test_beam.cpp, tests/solvers/test_explicit*.cpp,
// tests/validation/test_analytic_benchmarks.cpp), and the validation report lists them.
//
// 1. Clamped rod under a tip force (model only: linear statics at the reference state). With
//    k_s = GA/s the shear term stores 1/2 GA gamma^2 per unit length, gamma = chord angle minus
//    mean section rotation: a Timoshenko beam of shear factor 1. Under a tip force the bond
//    moments equal the beam moment at the bond midpoints, so the node rotations are exact and
//    the deflection is their trapezoidal rule:
//      w_tip = P L^3/(3EI) + P L/(GA) - P L s^2/(12 EI)   (exact for this model),
//    a relative deficit s^2/(4 L^2) of the bending part (0.06 % at s = d, L = 20 d).
// 2. Head-on collision of two equal spheres (explicit path, no friction): the rebound speed over
//    the approach speed against the set restitution, and for an elastic Hertz collision the
//    peak overlap and the contact duration against Hertz's impact solution.
// 3. A sphere on a tilted wall under gravity (explicit path, Hooke contact, mu = 0.3, rolling
//    blocked by a huge rotational inertia): it sticks below atan(mu) and slides at
//    g (sin alpha - mu cos alpha) above.
// 4. Limit load of the shallow von Mises truss of bonded spheres (arch_study.hpp), extrapolated
//    to zero spacing, against the continuum truss of clamped Reissner beams solved by shooting.
#include <string>
#include <vector>

#include "src/core/state.hpp"
#include "src/scene/scene.hpp"

namespace tangle::validation {

/// One computed quantity against its independent reference.
struct BenchmarkResult {
  std::string name;           ///< what is run, e.g. "cantilever tip deflection, s = d"
  std::string quantity;       ///< what is compared, with its unit, e.g. "tip deflection [m]"
  double value = 0;           ///< computed, in the unit of `quantity`
  double reference = 0;       ///< independent reference, in the unit of `quantity`
  double error = 0;           ///< relative error |value / reference - 1| [-]
  double tolerance = 0;       ///< largest relative error the tests accept [-]
  std::string reference_doc;  ///< one line: where the reference comes from (closed form named)
  double wall_seconds = 0;    ///< wall time of the computation [s]
};

/// Every benchmark below; quick = the cheap variants (each well under 10 s), otherwise also the
/// restitution series over both laws and the truss at finer spacings and increments.
std::vector<BenchmarkResult> run_analytic_benchmarks(bool quick);

// ---- 1. clamped rod under a tip load -------------------------------------------------------

/// Generalised displacement (3 translations [m], 3 rotations [rad]) of the last sphere of a
/// single bonded particle whose first sphere is clamped, under a generalised load on the last
/// sphere (3 forces [N], 3 moments [N m]): linear statics at the reference state (the bond
/// Hessian on the free dofs, factorised by LDLT).
Vec6 clamped_tip_response(const System& rod, const Vec6& tip_load);

/// Timoshenko tip deflection of a cantilever of length L [m] under a tip force P [N], bending
/// rigidity EI [N m^2], shear rigidity GA [N] with shear factor 1: P L^3/(3 EI) + P L/(GA) [m].
double timoshenko_tip_deflection(double force, double length, double EI, double GA);

/// Tip deflection of the bonded rod at sphere spacing s [m]: the Timoshenko value minus the
/// trapezoidal-rule deficit P L s^2/(12 EI) [m] (exact for the model).
double bonded_rod_tip_deflection(double force, double length, double spacing, double EI, double GA);

/// Steel rod (E = 200 GPa, nu = 0.3) of circular section d = 0.45 mm and length 20 d, spheres at
/// spacing s = spacing_over_d d (L / s whole), placed in an arbitrary orientation, under a tip
/// force of 1 mN normal to it: tip deflection against the continuum Timoshenko beam, tolerance
/// s^2 / (2 L^2), twice the bound s^2 / (4 L^2) on the relative discretisation deficit.
BenchmarkResult cantilever_vs_timoshenko(double spacing_over_d);

/// The same rod against bonded_rod_tip_deflection; tolerance 1e-7 (round-off of the solve).
BenchmarkResult cantilever_vs_bonded_rod(double spacing_over_d);

// ---- 2. head-on collision of two spheres ---------------------------------------------------

/// Two spheres (d = 0.45 mm, 0.73 mg) meeting head on at 0.02 m/s, K_n = 1e5 N/m (Hertz) or
/// 1e3 N/m (Hooke), time step 0.02 of the stable estimate: rebound over approach speed against
/// the set restitution e in [0, 1]. Tolerance 1.5 % (Hooke) and 0.5 % (Hertz): the damping force
/// sees half-step velocities, an O(omega dt) error; 0.1 % without damping (e = 1).
BenchmarkResult collision_restitution(const std::string& law, double restitution);

/// The elastic Hertz collision of collision_restitution: peak overlap against the energy balance
/// 1/2 m_eff v^2 = (2/5) K_n delta_max^(5/2) / sqrt(d_eff); tolerance 1e-4 (the Verlet error).
BenchmarkResult hertz_peak_overlap();

/// The elastic Hertz collision: contact duration against Hertz's impact time
/// 2 I delta_max / v, I = integral_0^1 (1 - x^(5/2))^(-1/2) dx = (2/5) B(2/5, 1/2) = 1.4716;
/// tolerance 1e-4 (gap crossings interpolated within the step).
BenchmarkResult hertz_contact_duration();

// ---- 3. a sphere on a tilted wall ----------------------------------------------------------

/// A single sphere starting at rest on a plane through the origin whose normal is tilted by
/// alpha from the vertical, under gravity, with a Hooke contact, tangential spring and Coulomb
/// cap (static = dynamic friction); contact restitution 0.5; stable time step x 0.5.
struct RampOptions {
  double tilt = 0;                      ///< alpha, the wall normal from the vertical [rad]
  double inertia_factor = 1;            ///< rotational inertia over 2/5 m r^2 [-]; 1e12 blocks rolling
  double duration = 0.1;                ///< simulated time [s]
  int samples = 3;                      ///< downhill-displacement samples at equal times over the run
  double radius = 0.5e-3;               ///< r [m]
  double mass = 1e-6;                   ///< m [kg]
  double normal_stiffness = 1e3;        ///< Hooke K_n [N/m]
  double tangential_ratio = 2.0 / 7.0;  ///< k_t / K_n [-]
  double friction = 0.3;                ///< mu [-]
  double gravity = 9.81;                ///< g [m/s^2]
};

/// What a ramp run measured.
struct RampResult {
  Vec3 normal = Vec3::Zero();     ///< wall normal (sin alpha, 0, cos alpha)
  Vec3 downhill = Vec3::Zero();   ///< downhill direction in the wall (cos alpha, 0, -sin alpha)
  std::vector<double> t, s;       ///< sample times [s] and downhill displacement from the start [m]
  double max_abs_displacement = 0;  ///< largest |s| over every step [m]
  double cap_stretch = 0;         ///< spring stretch at the Coulomb cap, mu m g cos(alpha) / k_t [m]
  Vec3 velocity = Vec3::Zero();   ///< of the sphere at the end [m/s]
  Vec3 spin = Vec3::Zero();       ///< angular velocity at the end [rad/s]
  double contact_point_speed = 0; ///< |v + omega x (-r n)| at the end [m/s]
  double spring_force = 0;        ///< |k_t xi| of the wall contact at the end [N]
  double normal_force = 0;        ///< F_n of the wall contact at the end [N]
  double time = 0;                ///< simulated time at the end [s]
  double wall_seconds = 0;        ///< [s]
};

/// Runs the sphere from rest at its static overlap m g cos(alpha) / K_n. Throws InputError for
/// a tilt outside [0, 90) deg, a non-positive duration or fewer than one sample.
RampResult run_ramp(const RampOptions& options);

/// Acceleration [m/s^2] through three displacement samples (the run needs samples = 3): exact
/// for a uniform acceleration, and so is the integrator.
double uniform_acceleration(const RampResult& run);

/// A benchmark with the run it was measured on, for further physics checks.
struct RampBenchmark {
  BenchmarkResult benchmark;
  RampResult run;
};

/// Rolling blocked, alpha = atan(mu) - degrees_below_friction_angle, run 0.05 s. From rest the
/// spring (undamped in the tangent plane) would overshoot to 2 xi_eq, xi_eq = rho xi_c with
/// rho = tan(alpha) / mu; for 1/2 < rho < 1 the contact slips once: it reaches the cap at
/// s = xi_c, then decelerates at g (mu cos - sin) and stops after a further slip of
/// xi_c (2 rho - 1) / (2 (1 - rho)); from then on it sticks, the spring oscillating between xi_c
/// and (2 rho - 1) xi_c. Compared: the peak |s| against that prediction, tolerance 1 %.
/// Throws InputError unless 1/2 < rho < 1.
RampBenchmark sticking_below_friction_angle(double degrees_below_friction_angle);

/// Rolling blocked, alpha = atan(mu) + degrees_above_friction_angle, run 0.1 s: the uniform
/// acceleration (from the displacement at 1/3, 2/3 and 3/3 of the run) against
/// g (sin alpha - mu cos alpha), tolerance 1e-6 (the integrator is exact for it).
/// Throws InputError for alpha outside (atan mu, 90) deg.
RampBenchmark sliding_above_friction_angle(double degrees_above_friction_angle);

// ---- 4. shallow-arch limit load ------------------------------------------------------------

/// Limit load of the default truss, extrapolated to zero sphere spacing from runs at fixed
/// increments increment_over_h h at spacings s and s/2 (Richardson, second order: the discrete
/// members' error falls as s^2), against the continuum truss of clamped elastic beams
/// (arch_elastica_limit), whose pinned variant reproduces the von Mises closed form. Quick
/// (increment_over_h > 1/100): s = d, d/2, tolerance 2e-4; otherwise s = d/2, d/4, tolerance 5e-5
/// (what is left is the increment's error and the next order in s). Throws InputError unless
/// 0 < increment_over_h <= 0.05.
BenchmarkResult arch_limit_load(double increment_over_h);

}  // namespace tangle::validation
