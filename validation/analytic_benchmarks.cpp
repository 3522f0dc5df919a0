#include "validation/analytic_benchmarks.hpp"

#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <sstream>

#include "models/dofs.hpp"
#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "solvers/explicit_solver.hpp"
#include "src/build/bond_reference.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "validation/arch_study.hpp"

namespace tangle::validation {
namespace {

using Clock = std::chrono::steady_clock;

/// Wall time from `start` to now [s].
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// The result with its relative error |value / reference - 1|.
BenchmarkResult compared(std::string name, std::string quantity, double value, double reference, double tolerance,
                         std::string reference_doc, double wall_seconds) {
  return {std::move(name),  std::move(quantity), value, reference, std::abs(value / reference - 1),
          tolerance,        std::move(reference_doc), wall_seconds};
}

/// "s = d", "s = d/4", "s = 0.3 d".
std::string spacing_label(double spacing_over_d) {
  const double divisor = 1 / spacing_over_d;
  std::ostringstream label;
  label << "s = ";
  if (divisor == 1)
    label << "d";
  else if (divisor == std::round(divisor))
    label << "d/" << divisor;
  else
    label << spacing_over_d << " d";
  return label.str();
}

// ---- 1. clamped rod --------------------------------------------------------------------------

constexpr double kRodDiameter = 0.45e-3;      // d [m]
constexpr double kRodLengthOverD = 20;        // L / d
constexpr double kRodTipForce = 1e-3;         // P [N]

/// The steel rod of the cantilever benchmarks, built by the particle builder.
struct CantileverRod {
  BuiltScene built;
  BeamStiffness section;
  double length = 0, spacing = 0;  ///< [m]
  Vec3 load_direction;             ///< unit, normal to the rod
};

/// The rod at spacing spacing_over_d d; InputError unless L / s is a whole number.
CantileverRod cantilever_rod(double spacing_over_d) {
  const double bonds = kRodLengthOverD / spacing_over_d;
  if (!(spacing_over_d > 0) || std::abs(bonds - std::round(bonds)) > 1e-9 * bonds)
    throw InputError("cantilever: L / s = " + std::to_string(kRodLengthOverD) + " d / (" +
                     std::to_string(spacing_over_d) + " d) must be a whole number of bonds");
  SceneSpec scene;
  scene.source = "<cantilever>";
  MaterialSpec steel{"steel", 200e9, 0.3, 7850};
  scene.materials[steel.name] = steel;
  ShapeSpec rod;
  rod.name = "rod";
  rod.kind = "rod";
  rod.values.set("length", kRodLengthOverD * kRodDiameter);
  rod.sphere_diameter = kRodDiameter;
  rod.spacing = spacing_over_d * kRodDiameter;
  rod.section.kind = SectionSpec::Kind::Circle;
  rod.section.diameter = kRodDiameter;
  rod.material = steel.name;
  scene.shapes[rod.name] = rod;
  PlacementSpec placement;
  placement.name = "R";
  placement.shape = rod.name;
  placement.rotation_deg = Vec3(17.0, -31.0, 11.0);  // arbitrary body frames and direction
  scene.particles.push_back(placement);

  CantileverRod c;
  c.built = build_scene(scene);
  // The reference rigidities from the closed forms of a circle, not from the code's mapping.
  const double pi = 3.14159265358979323846, D = kRodDiameter, E = steel.young_modulus;
  const double G = E / (2 * (1 + steel.poisson_ratio)), A = pi * D * D / 4, I = pi * std::pow(D, 4) / 64;
  c.section.EA = E * A;
  c.section.GA = G * A;
  c.section.EI1 = c.section.EI2 = E * I;
  c.section.GJ = G * 2 * I;
  c.length = rod.values.number("length");
  c.spacing = c.length / static_cast<double>(c.built.system.bonds.size());
  const Spheres& s = c.built.system.spheres;
  const Vec3 axis = (s.x.back() - s.x.front()).normalized();
  c.load_direction = axis.unitOrthogonal();
  return c;
}

/// Tip deflection [m] of the rod along its load direction under the benchmark's tip force.
double cantilever_tip_deflection(const CantileverRod& c) {
  Vec6 load = Vec6::Zero();
  load.head<3>() = kRodTipForce * c.load_direction;
  return clamped_tip_response(c.built.system, load).head<3>().dot(c.load_direction);
}

// ---- 2. head-on collision --------------------------------------------------------------------

constexpr double kBallRadius = 0.225e-3;   // [m]
constexpr double kBallMass = 7.3e-7;       // [kg]
constexpr double kBallSpeed = 0.01;        // of each sphere toward the other [m/s]
constexpr double kInitialGap = 0.01e-3;    // [m]
constexpr double kSeparatedGap = 0.005e-3; // the run stops at this gap after the contact [m]
constexpr long kMaxCollisionSteps = 2000000;
constexpr double kHertzStiffness = 1e5, kHookeStiffness = 1e3;  // K_n [N/m]

/// Appends a particle of one sphere at the origin, at rest, of rotational inertia
/// inertia_factor 2/5 m r^2.
void add_single_sphere(System& system, const std::string& name, double radius, double mass, double inertia_factor) {
  const int i = static_cast<int>(system.spheres.size());
  Particle p;
  p.name = name;
  p.first_sphere = i;
  p.sphere_count = 1;
  Spheres& s = system.spheres;
  s.resize(i + 1);
  s.radius[i] = radius;
  s.mass[i] = mass;
  s.inertia[i] = inertia_factor * 0.4 * mass * radius * radius;
  s.particle[i] = static_cast<int>(system.particles.size());
  system.particles.push_back(p);
}

/// What a head-on collision measured.
struct Collision {
  double restitution = 0;       ///< rebound over approach speed [-]
  double contact_duration = 0;  ///< [s]
  double peak_overlap = 0;      ///< [m]
  double wall_seconds = 0;      ///< [s]
};

/// Runs the collision of collision_restitution until the spheres are kSeparatedGap apart again.
Collision head_on_collision(const std::string& law, double restitution) {
  const auto start = Clock::now();
  ModelSpec scene;
  scene.law = law;
  scene.restitution = restitution;
  scene.friction = 0;
  scene.normal_stiffness = law == "hertz" ? kHertzStiffness : kHookeStiffness;
  System system;
  for (const char* name : {"s0", "s1"}) add_single_sphere(system, name, kBallRadius, kBallMass, 1);
  system.spheres.x[1] = Vec3(2 * kBallRadius + kInitialGap, 0, 0);
  system.spheres.v[0] = Vec3(kBallSpeed, 0, 0);
  system.spheres.v[1] = Vec3(-kBallSpeed, 0, 0);
  system.exclusions.finalize();
  Model model(system, scene);
  ExplicitOptions options;
  options.safety = 0.02;
  ExplicitSolver solver(system, model, {}, options);
  auto gap = [&] { return (system.spheres.x[1] - system.spheres.x[0]).norm() - 2 * kBallRadius; };
  Collision c;
  double touch_time = -1, release_time = -1, previous_gap = gap(), previous_time = 0;
  for (long k = 0; k < kMaxCollisionSteps && !(release_time >= 0 && previous_gap > kSeparatedGap); ++k) {
    solver.step();
    const double g = gap(), t = solver.time();
    // Gap crossings interpolated linearly within the step.
    auto crossing = [&] { return previous_time + (t - previous_time) * previous_gap / (previous_gap - g); };
    if (previous_gap >= 0 && g < 0 && touch_time < 0) touch_time = crossing();
    if (previous_gap < 0 && g >= 0) release_time = crossing();
    c.peak_overlap = std::max(c.peak_overlap, -g);
    previous_gap = g;
    previous_time = t;
  }
  TANGLE_CHECK(touch_time >= 0 && release_time >= 0, "the spheres must collide and separate");
  c.restitution = (system.spheres.v[1].x() - system.spheres.v[0].x()) / (2 * kBallSpeed);
  c.contact_duration = release_time - touch_time;
  c.wall_seconds = seconds_since(start);
  return c;
}

/// Peak overlap [m] of the elastic Hertz collision by energy balance.
double hertz_peak_overlap_reference() {
  const double m_eff = 0.5 * kBallMass, v = 2 * kBallSpeed, d_eff = effective_diameter(kBallRadius, kBallRadius);
  return std::pow(5 * m_eff * v * v * std::sqrt(d_eff) / (4 * kHertzStiffness), 0.4);
}

// ---- 3. tilted wall --------------------------------------------------------------------------

constexpr double kDegree = M_PI / 180;
constexpr double kBlockedRolling = 1e12;  // inertia factor that blocks rolling at this scale

/// atan(mu) of the default ramp [rad].
double friction_angle() { return std::atan(RampOptions{}.friction); }

/// Ramp options with rolling blocked.
RampOptions blocked_ramp(double tilt, double duration, int samples) {
  RampOptions o;
  o.tilt = tilt;
  o.inertia_factor = kBlockedRolling;
  o.duration = duration;
  o.samples = samples;
  return o;
}

}  // namespace

// ---- 1. clamped rod --------------------------------------------------------------------------

Vec6 clamped_tip_response(const System& rod, const Vec6& tip_load) {
  TANGLE_CHECK(rod.particles.size() == 1 && rod.spheres.size() >= 2, "a single particle of two spheres or more");
  ModelSpec bonds_only;
  bonds_only.self_contact = false;
  bonds_only.friction = 0;
  const Model model(rod, bonds_only);
  const int tip = static_cast<int>(rod.spheres.size()) - 1;
  const Eigen::SparseMatrix<double> H = model.hessian(rod.spheres);
  DofMask mask(rod.spheres.size());
  mask.fix_sphere(0);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(H.rows());
  f.segment<6>(kDofsPerSphere * tip) = tip_load;
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(mask.restrict(H));
  TANGLE_CHECK(ldlt.info() == Eigen::Success, "the clamped rod's stiffness must factorise");
  return mask.expand(ldlt.solve(mask.restrict(f))).segment<6>(kDofsPerSphere * tip);
}

double timoshenko_tip_deflection(double force, double length, double EI, double GA) {
  return force * length * length * length / (3 * EI) + force * length / GA;
}

double bonded_rod_tip_deflection(double force, double length, double spacing, double EI, double GA) {
  return timoshenko_tip_deflection(force, length, EI, GA) - force * length * spacing * spacing / (12 * EI);
}

BenchmarkResult cantilever_vs_timoshenko(double spacing_over_d) {
  const auto start = Clock::now();
  const CantileverRod c = cantilever_rod(spacing_over_d);
  const double w = cantilever_tip_deflection(c);
  return compared("cantilever tip deflection vs Timoshenko, " + spacing_label(spacing_over_d), "tip deflection [m]", w,
                  timoshenko_tip_deflection(kRodTipForce, c.length, c.section.EI1, c.section.GA),
                  0.5 * c.spacing * c.spacing / (c.length * c.length),
                  "Timoshenko cantilever, shear factor 1: P L^3/(3 EI) + P L/(GA)", seconds_since(start));
}

BenchmarkResult cantilever_vs_bonded_rod(double spacing_over_d) {
  const auto start = Clock::now();
  const CantileverRod c = cantilever_rod(spacing_over_d);
  const double w = cantilever_tip_deflection(c);
  return compared("cantilever tip deflection vs bonded-rod formula, " + spacing_label(spacing_over_d),
                  "tip deflection [m]", w,
                  bonded_rod_tip_deflection(kRodTipForce, c.length, c.spacing, c.section.EI1, c.section.GA), 1e-7,
                  "Timoshenko P L^3/(3 EI) + P L/(GA) minus the bonded rod's trapezoidal-rule deficit P L s^2/(12 EI)",
                  seconds_since(start));
}

// ---- 2. head-on collision --------------------------------------------------------------------

BenchmarkResult collision_restitution(const std::string& law, double restitution) {
  const Collision c = head_on_collision(law, restitution);
  const bool hertz = law == "hertz";
  std::ostringstream name;
  name << (hertz ? "Hertz" : "Hooke") << " pair collision, e = " << restitution;
  const double tolerance = restitution == 1 ? 1e-3 : hertz ? 0.005 : 0.015;
  return compared(name.str(), "restitution (rebound / approach speed) [-]", c.restitution, restitution, tolerance,
                  hertz ? "set restitution e; damping 2 sqrt(5/6) beta(e) sqrt(m_eff dF_n/ddelta) (Tsuji et al. 1992)"
                        : "set restitution e; damping 2 beta(e) sqrt(m_eff K_n), exact for the linear oscillator",
                  c.wall_seconds);
}

BenchmarkResult hertz_peak_overlap() {
  const Collision c = head_on_collision("hertz", 1.0);
  return compared("Hertz pair elastic collision, peak overlap", "peak overlap [m]", c.peak_overlap,
                  hertz_peak_overlap_reference(), 1e-4,
                  "energy balance 1/2 m_eff v^2 = (2/5) K_n delta_max^(5/2) / sqrt(d_eff)", c.wall_seconds);
}

BenchmarkResult hertz_contact_duration() {
  const Collision c = head_on_collision("hertz", 1.0);
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);  // (2/5) B(2/5, 1/2)
  return compared("Hertz pair elastic collision, contact duration", "contact duration [s]", c.contact_duration,
                  2 * integral * hertz_peak_overlap_reference() / (2 * kBallSpeed), 1e-4,
                  "Hertz impact: t_c = 2 (2/5) B(2/5, 1/2) delta_max / v = 2.9432 delta_max / v", c.wall_seconds);
}

// ---- 3. tilted wall --------------------------------------------------------------------------

RampResult run_ramp(const RampOptions& o) {
  if (!(o.tilt >= 0 && o.tilt < 90 * kDegree))
    throw InputError("ramp: tilt " + std::to_string(o.tilt / kDegree) + " deg must lie in [0, 90)");
  if (!(o.duration > 0)) throw InputError("ramp: duration must be > 0, got " + std::to_string(o.duration));
  if (o.samples < 1) throw InputError("ramp: samples must be >= 1, got " + std::to_string(o.samples));
  const auto start = Clock::now();
  RampResult r;
  r.normal = Vec3(std::sin(o.tilt), 0, std::cos(o.tilt));
  r.downhill = Vec3(std::cos(o.tilt), 0, -std::sin(o.tilt));
  const double k_t = o.tangential_ratio * o.normal_stiffness;
  r.cap_stretch = o.friction * o.mass * o.gravity * std::cos(o.tilt) / k_t;
  ModelSpec scene;
  scene.law = "hooke";
  scene.normal_stiffness = o.normal_stiffness;
  scene.tangential_ratio = o.tangential_ratio;
  scene.friction = o.friction;
  scene.restitution = 0.5;
  scene.gravity = Vec3(0, 0, -o.gravity);
  scene.walls.push_back({"ramp", Vec3::Zero(), r.normal});
  System system;
  add_single_sphere(system, "ball", o.radius, o.mass, o.inertia_factor);
  Spheres& s = system.spheres;
  const Vec3 x0 = (o.radius - o.mass * o.gravity * std::cos(o.tilt) / o.normal_stiffness) * r.normal;
  s.x[0] = x0;
  system.exclusions.finalize();
  Model model(system, scene);
  TANGLE_CHECK(o.friction == 0 || model.has_friction(), "the ramp must assemble the friction term");
  ExplicitSolver solver(system, model, {}, ExplicitOptions{});
  auto downhill_displacement = [&] { return (s.x[0] - x0).dot(r.downhill); };
  for (int k = 1; k <= o.samples; ++k) {
    while (solver.time() < o.duration * k / o.samples) {
      solver.step();
      r.max_abs_displacement = std::max(r.max_abs_displacement, std::abs(downhill_displacement()));
    }
    r.t.push_back(solver.time());
    r.s.push_back(downhill_displacement());
  }
  r.velocity = s.v[0];
  r.spin = s.omega[0];
  r.contact_point_speed = (s.v[0] + s.omega[0].cross(-o.radius * r.normal)).norm();
  const BoundaryContactHistory* wall = model.boundary_contacts()->contact(0, 0);
  TANGLE_CHECK(wall != nullptr, "one sphere-wall friction contact");
  r.spring_force = k_t * wall->xi.norm();
  r.normal_force = wall->fn;
  r.time = solver.time();
  r.wall_seconds = seconds_since(start);
  return r;
}

double uniform_acceleration(const RampResult& u) {
  TANGLE_CHECK(u.t.size() == 3 && u.s.size() == 3, "the acceleration needs exactly three samples");
  const double h1 = u.t[1] - u.t[0], h2 = u.t[2] - u.t[1];
  return 2 * ((u.s[2] - u.s[1]) / h2 - (u.s[1] - u.s[0]) / h1) / (h1 + h2);
}

RampBenchmark sticking_below_friction_angle(double degrees_below_friction_angle) {
  const double tilt = friction_angle() - degrees_below_friction_angle * kDegree;
  const double rho = std::tan(tilt) / RampOptions{}.friction;
  if (!(tilt > 0 && rho > 0.5 && rho < 1))
    throw InputError("sticking ramp: " + std::to_string(degrees_below_friction_angle) +
                     " deg below atan(mu) must give 1/2 < tan(alpha) / mu < 1");
  RampBenchmark b;
  b.run = run_ramp(blocked_ramp(tilt, 0.05, 40));
  const double predicted = b.run.cap_stretch * (1 + (2 * rho - 1) / (2 * (1 - rho)));
  std::ostringstream name;
  name << "sphere on a wall " << degrees_below_friction_angle << " deg below the friction angle (sticks)";
  b.benchmark = compared(name.str(), "peak downhill displacement [m]", b.run.max_abs_displacement, predicted, 0.01,
                         "one slip from rest then stick: xi_c (1 + (2 rho - 1) / (2 (1 - rho))), rho = tan(alpha) / mu",
                         b.run.wall_seconds);
  return b;
}

RampBenchmark sliding_above_friction_angle(double degrees_above_friction_angle) {
  const double tilt = friction_angle() + degrees_above_friction_angle * kDegree;
  if (!(degrees_above_friction_angle > 0 && tilt < 90 * kDegree))
    throw InputError("sliding ramp: " + std::to_string(degrees_above_friction_angle) +
                     " deg above atan(mu) must give atan(mu) < alpha < 90 deg");
  const RampOptions o = blocked_ramp(tilt, 0.1, 3);
  RampBenchmark b;
  b.run = run_ramp(o);
  std::ostringstream name;
  name << "sphere on a wall " << degrees_above_friction_angle << " deg above the friction angle (slides)";
  b.benchmark = compared(name.str(), "downhill acceleration [m/s^2]", uniform_acceleration(b.run),
                         o.gravity * (std::sin(tilt) - o.friction * std::cos(tilt)), 1e-6,
                         "Coulomb sliding on an incline: g (sin alpha - mu cos alpha)", b.run.wall_seconds);
  return b;
}

// ---- 4. shallow-arch limit load --------------------------------------------------------------

BenchmarkResult arch_limit_load(double increment_over_h) {
  if (!(increment_over_h > 0 && increment_over_h <= 0.05))
    throw InputError("arch limit load: the increment over h must lie in (0, 0.05], got " +
                     std::to_string(increment_over_h));
  const auto start = Clock::now();
  const bool quick = increment_over_h > 1.0 / 100;
  ArchOptions o = fixed_increment_arch(increment_over_h);
  o.spacing = (quick ? 1.0 : 0.5) * o.diameter;
  const double coarse = run_arch(o).limit_load;
  o.spacing /= 2;
  const double fine = run_arch(o).limit_load;
  const double extrapolated = (4 * fine - coarse) / 3;
  std::ostringstream name;
  name << "von Mises truss limit load, fixed increments h/" << 1 / increment_over_h << ", s = "
       << (quick ? "d and d/2" : "d/2 and d/4") << " extrapolated to s = 0";
  return compared(name.str(), "limit load [N]", extrapolated, arch_elastica_limit(o).limit_load, quick ? 2e-4 : 5e-5,
                  "continuum truss: two Reissner beams clamped at both ends, by shooting", seconds_since(start));
}

// ---- all -------------------------------------------------------------------------------------

std::vector<BenchmarkResult> run_analytic_benchmarks(bool quick) {
  std::vector<BenchmarkResult> results;
  for (double spacing_over_d : {1.0, 0.25}) {
    results.push_back(cantilever_vs_timoshenko(spacing_over_d));
    results.push_back(cantilever_vs_bonded_rod(spacing_over_d));
  }
  results.push_back(hertz_peak_overlap());
  results.push_back(hertz_contact_duration());
  if (quick) {
    results.push_back(collision_restitution("hertz", 0.5));
  } else {
    for (const char* law : {"hertz", "hooke"})
      for (double e : {0.3, 0.5, 0.9}) results.push_back(collision_restitution(law, e));
    results.push_back(collision_restitution("hertz", 1.0));
  }
  results.push_back(sticking_below_friction_angle(2).benchmark);
  results.push_back(sliding_above_friction_angle(2).benchmark);
  results.push_back(arch_limit_load(quick ? 1.0 / 25 : 1.0 / 100));
  return results;
}

}  // namespace tangle::validation
