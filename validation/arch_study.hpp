#pragma once
// Snap-through of a shallow von Mises truss of bonded spheres on the quasi-static path
// (docs/design.md §7): two straight members of a polyline (-a, 0, 0) - (0, 0, h) - (a, 0, 0), both ends
// clamped, the apex sphere driven down (displacement control, no rotation). F(w) rises to a
// limit load (the first maximum: under a dead load the truss would snap there), falls to a
// minimum past it and rises again on the far (inverted, stretched) stable branch. The default
// rise h = 2d over a half span of 20 d snaps before its members buckle (Euler load of a member
// ~ 4 pi^2 EI / L^2 above its axial force at the limit point). The members bend as well as
// shorten (their ends are clamped), so the limit load is above the pin-jointed truss's closed
// form; its reference is the continuum truss of clamped elastic beams (arch_elastica_limit).
#include <string>
#include <vector>

#include "solvers/quasistatic_solver.hpp"

namespace tangle::validation {

struct ArchOptions {
  double half_span = 20 * 0.45e-3;  ///< a [m]
  double rise = 2.0 * 0.45e-3;      ///< h [m]
  double diameter = 0.45e-3;        ///< sphere and wire diameter d [m]
  double young_modulus = 200e9;     ///< [Pa]
  double poisson_ratio = 0.3;       ///< [-]
  double spacing = 0.45e-3;         ///< largest sphere spacing along a member [m]
  double end_deflection = 2.5;      ///< drive the apex to w = end_deflection * h
  double increment = 0.02;          ///< first increment of w, over h
  double min_increment = 1e-4;      ///< over h
  double max_increment = 0.05;      ///< over h
  double tolerance = 1e-10;
  QuasiStaticOptions::Nonlinear nonlinear = QuasiStaticOptions::Nonlinear::Newton;
};

struct ArchResult {
  std::vector<double> w, force, energy;  ///< apex deflection [m], force on the apex [N], energy [J]
  double limit_load = 0, w_at_limit = 0;  ///< the first maximum of F [N], [m]
  double min_force = 0;                   ///< smallest F past the limit point [N]
  double final_force = 0, final_w = 0;    ///< at the end of the run
  double work_error = 0;                  ///< |int F dw - (E_end - E_0)| / (max |F| w_end)
  bool all_stable = true;                 ///< every increment ended at a stable equilibrium
  long increments = 0, iterations = 0;
  double wall_seconds = 0;
};

/// Default truss at fixed increments of w: increment = min = max = increment_over_h (over h).
ArchOptions fixed_increment_arch(double increment_over_h);

/// Runs the truss; the limit load is refined by a parabola through the three samples around
/// the maximum.
ArchResult run_arch(const ArchOptions& options);

/// Writes the F(w) series to a CSV file (w_m, w_over_h, force_N, energy_J).
void write_arch_csv(const ArchResult& result, const ArchOptions& options, const std::string& path);

/// Limit point of the continuum truss [N], [m].
struct ElasticaLimit {
  double limit_load = 0, w_at_limit = 0;
};

/// The continuum counterpart of the truss, independent of the model: each member a planar
/// extensible, shear-deformable (Reissner) beam of the circular wire (E A, G A with shear factor
/// 1, E I from the closed forms of the circle, G = E / (2 (1 + nu))), clamped at the support and
/// at the apex with their tangents at the stress-free angle atan(h / a), as the clamped spheres
/// and the driven apex sphere hold them. For a given apex deflection w the end force and moment
/// of a member are found by shooting (RK4 along the member, Newton on the three end conditions);
/// the drive's force is twice the vertical end force. The limit load is the first maximum over w
/// (golden section). With pinned = true both ends turn freely (zero end moments): the
/// pin-jointed von Mises truss, whose limit load has a closed form, which checks the shooting.
ElasticaLimit arch_elastica_limit(const ArchOptions& options, bool pinned = false);

}  // namespace tangle::validation
