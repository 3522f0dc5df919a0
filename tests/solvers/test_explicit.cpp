// Explicit path: energy conservation, restitution, static deflection under local damping.
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <random>

#include "models/dofs.hpp"
#include "models/model.hpp"
#include "solvers/explicit_solver.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "models/model_spec.hpp"
#include "protocols/scene.hpp"
#include "tests/core/scene_fixtures.hpp"
#include "tests/validation/expect_benchmark.hpp"
#include "validation/analytic_benchmarks.hpp"

namespace tangle {
namespace {

using test::scene_with_shape;

ShapeSpec staple(double theta) { return test::paper_staple(theta); }

void place(SceneSpec& scene, const std::string& name, const std::string& shape, const Vec3& at) {
  PlacementSpec p;
  p.name = name;
  p.shape = shape;
  p.position = at;
  scene.particles.push_back(p);
}

// Velocity Verlet conserves a shadow energy that differs from the energy by O(dt^2): the energy
// of a staple vibrating freely oscillates without drift, and the largest deviation from its
// start over a fixed simulated time falls by four when dt halves (second order). For a
// harmonic mode of frequency omega the deviation is at most (omega dt)^2 / 4 of its energy, and
// omega_max dt = 2 safety for dt = safety sqrt(m/k): the bound safety^2 of the whole.
double max_energy_deviation(double safety, double* drift) {
  SceneSpec scene = scene_with_shape(staple(60));
  ModelSpec conservative;
  conservative.friction = 0;
  conservative.restitution = 1;
  place(scene, "A", "staple", Vec3::Zero());
  BuiltScene built = build_scene(scene);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 1);
  Spheres& s = built.system.spheres;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.v[i] = Vec3(g(rng), g(rng), g(rng)) * 0.05;
    s.omega[i] = Vec3(g(rng), g(rng), g(rng)) * 50.0;
  }
  Model model(built.system, conservative);
  ExplicitOptions options;
  options.safety = safety;
  ExplicitSolver solver(built.system, model, {}, options);
  const double e0 = solver.kinetic_energy() + solver.potential_energy();
  const int steps = static_cast<int>(std::lround(5000 / safety)), window = steps / 10;
  double max_dev = 0, early = 0, late = 0;
  for (int k = 0; k < steps; ++k) {
    solver.step();
    const double e = solver.kinetic_energy() + solver.potential_energy();
    max_dev = std::max(max_dev, std::abs(e - e0) / e0);
    if (k < window) early += e / window;
    if (k >= steps - window) late += e / window;
  }
  EXPECT_GT(solver.potential_energy(), 0.1 * e0) << "the staple must actually deform";
  *drift = std::abs(late - early) / e0;
  return max_dev;
}

TEST(Explicit, EnergyIsConservedWithoutDampingToSecondOrderInTheTimeStep) {
  const double safety[3] = {0.5, 0.25, 0.125};
  double deviation[3], drift[3];
  for (int k = 0; k < 3; ++k) {
    deviation[k] = max_energy_deviation(safety[k], &drift[k]);
    EXPECT_LT(deviation[k], safety[k] * safety[k]);
    EXPECT_LT(drift[k], 1e-3 * deviation[k]) << "no drift beyond the averaging of the oscillation";
  }
  std::printf("energy deviations %g %g %g, drifts %g %g %g\n", deviation[0], deviation[1], deviation[2], drift[0], drift[1], drift[2]);
  EXPECT_NEAR(deviation[0] / deviation[1], 4.0, 0.1) << "the deviation must scale as dt^2";
  EXPECT_NEAR(deviation[1] / deviation[2], 4.0, 0.1) << "the deviation must scale as dt^2";
}

// Two single-sphere particles meeting head on: the rebound speed ratio is the set restitution
// (validation/analytic_benchmarks.hpp collision_restitution: 1.5 % for Hooke, 0.5 % for
// Hertz, 0.1 % without damping).
TEST(Explicit, CollisionReproducesRestitution) {
  for (double e : {0.3, 0.5, 0.9}) {
    test::expect_within_tolerance(validation::collision_restitution("hooke", e));
    test::expect_within_tolerance(validation::collision_restitution("hertz", e));
  }
  test::expect_within_tolerance(validation::collision_restitution("hertz", 1.0));
}

// A rod boundary driven at v (reached over a ramp) follows the ramp's closed form, carries the
// step's velocity, and pushes a free straight wire: the wire's momentum grows by the time
// integral of the rod's reaction (velocity Verlet's trapezoid), which checks the reaction
// against Newton's second law rather than against the contact sums that make it.
TEST(Explicit, DrivenBoundaryFollowsItsMotionAndItsReactionIsTheMomentumGiven) {
  ShapeSpec wire;
  wire.name = "wire";
  wire.kind = "rod";
  wire.values.set("length", 4e-3);
  wire.sphere_diameter = wire.spacing = 0.45e-3;
  wire.section.width = 0.48e-3;
  wire.section.thickness = 0.43e-3;
  wire.material = "steel";
  SceneSpec scene = scene_with_shape(wire);
  place(scene, "W", "wire", Vec3::Zero());  // along x from 0 to 4 mm
  BuiltScene built = build_scene(scene);
  ModelSpec spec;
  spec.friction = 0.3;
  spec.rods.push_back({"pusher", 2e-3, 0.75e-3, 0.5e-3});  // beside the wire's middle, 0.025 mm away
  Model model(built.system, spec);
  ExplicitSolver solver(built.system, model, {}, ExplicitOptions{});
  const Vec3 v(0, -0.5, 0);
  const double ramp = 2e-5;
  solver.set_boundary_motion(0, v, ramp);
  const Boundary& rod = *model.boundary_contacts()->boundaries()[0];
  const Vec3 start = rod.position();
  auto momentum = [&] {
    Vec3 p = Vec3::Zero();
    for (std::size_t i = 0; i < built.system.spheres.size(); ++i)
      p += built.system.spheres.mass[i] * built.system.spheres.v[i];
    return p;
  };
  const Vec3 p0 = momentum();
  Vec3 impulse = 0.5 * solver.time_step() * model.boundary_contacts()->reaction(0);
  int touching = 0;
  for (int k = 0; k < 4000; ++k) {
    solver.step();
    const Vec3& r = model.boundary_contacts()->reaction(0);
    impulse += (k == 3999 ? 0.5 : 1.0) * solver.time_step() * r;
    touching += r.norm() > 0;
  }
  const double t = solver.time();
  ASSERT_GT(t, ramp);
  EXPECT_NEAR((rod.position() - start - v * (t - 0.5 * ramp)).norm(), 0, 1e-12);
  EXPECT_NEAR((rod.velocity - v).norm(), 0, 1e-9);
  ASSERT_GT(touching, 100) << "the rod must reach the wire";
  const Vec3 gained = momentum() - p0;
  EXPECT_LT(gained.y(), 0) << "pushed along the rod's motion";
  EXPECT_NEAR((gained - impulse).norm(), 0, 1e-9 * impulse.norm());
}

// A cantilever rod under a small tip load, with Cundall damping, comes to rest at the
// deflection of the linear static problem K u = f of the same model.
TEST(Explicit, LocalDampingSettlesToStaticDeflection) {
  ShapeSpec rod;
  rod.name = "rod";
  rod.kind = "rod";
  rod.values.set("length", 8e-3);
  rod.sphere_diameter = rod.spacing = 0.45e-3;
  rod.section.width = 0.48e-3;
  rod.section.thickness = 0.43e-3;
  rod.material = "steel";
  SceneSpec scene = scene_with_shape(rod);
  place(scene, "R", "rod", Vec3::Zero());
  ModelSpec bonds_only;
  bonds_only.self_contact = false;
  BuiltScene built = build_scene(scene);
  const int n = static_cast<int>(built.system.spheres.size());
  const int tip = n - 1;
  const Vec3 load(0, 0, -2e-3);  // 2 mN

  Model model(built.system, bonds_only);
  EXPECT_FALSE(model.has_contact());
  DofMask mask(n);
  mask.fix_sphere(0);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(6 * n);
  f.segment<3>(6 * tip) = load;
  const Eigen::SparseMatrix<double> K = mask.restrict(model.hessian(built.system.spheres));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd u = mask.expand(ldlt.solve(mask.restrict(f)));
  const double static_tip = u[6 * tip + 2];

  ExplicitOptions options;
  options.local_damping = 0.7;
  ExplicitSolver solver(built.system, model, {{"clamp", {0}, Vec3::Zero()}}, options);
  solver.set_external_force(tip, load);
  const double z0 = built.system.spheres.x[tip].z();
  for (int k = 0; k < 200000; ++k) solver.step();
  const double tip_deflection = built.system.spheres.x[tip].z() - z0;
  EXPECT_LT(static_tip, 0);
  EXPECT_NEAR(tip_deflection, static_tip, 0.005 * std::abs(static_tip));
  EXPECT_NEAR(solver.reaction("clamp").z(), -load.z(), 0.005 * std::abs(load.z()));
  EXPECT_LT(solver.kinetic_energy(), 1e-6 * std::abs(load.z() * static_tip));
}

// The stable step of the reference staple from the closed forms of docs/design.md §5.3: the
// stiffest modes are those of a tip sphere, which carries half a leg bond's wire mass
// m = rho A s / 2 (s the leg's spacing, w / ceil(w / d)) and J = 2/5 m r^2 on a bond of
// k_r = E A / s (axial, sqrt(m / k_r) = s sqrt(rho / (2 E))) and of bending, twist and shear
// coupling max(E I1, E I2, G J) / s + G A s / 4 (rotational). The contact mode of the
// self-contact term, sqrt(m / (2 k)), k = 3/2 K_n sqrt(0.05) + k_t at 5 % overlap, is slower.
// A time step above the estimate is refused, one just below it is taken.
TEST(Explicit, StableTimeStepIsTheClosedFormOfTheStiffestModeAndAboveItIsRefused) {
  SceneSpec scene = scene_with_shape(staple(90));
  place(scene, "A", "staple", Vec3::Zero());
  BuiltScene built = build_scene(scene);
  Model model(built.system, ModelSpec{});
  ASSERT_TRUE(model.has_contact());
  const double E = 200e9, G = E / 2.6, rho = 7850, b = 0.48e-3, h = 0.43e-3, r = 0.225e-3, d = 0.45e-3;
  const double A = b * h, I1 = b * h * h * h / 12, I2 = h * b * b * b / 12, ratio = h / b;
  const double J = b * h * h * h * (1.0 / 3 - 0.21 * ratio * (1 - std::pow(ratio, 4) / 12));
  const double s = 5.78e-3 / std::ceil(5.78e-3 / d), m = rho * A * s / 2;
  const double axial = s * std::sqrt(rho / (2 * E));
  const double rotational = std::sqrt(0.4 * m * r * r / (std::max({E * I1, E * I2, G * J}) / s + G * A * s / 4));
  const double contact = std::sqrt(m / (2 * (1.5e5 * std::sqrt(0.05) + 2.0 / 7.0 * 1e5)));
  const double closed_form = std::min({axial, rotational, contact});
  ASSERT_LT(rotational, axial);
  const double dt = stable_time_step(built.system, model);
  EXPECT_NEAR(dt / closed_form, 1.0, 1e-12);
  ExplicitOptions options;
  options.time_step = 1.001 * closed_form;
  try {
    ExplicitSolver solver(built.system, model, {}, options);
    FAIL() << "an unstable time step must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.time_step"), std::string::npos);
  }
  options.time_step = 0.999 * closed_form;
  EXPECT_EQ(ExplicitSolver(built.system, model, {}, options).time_step(), options.time_step);
  options.time_step = -1;
  EXPECT_THROW(ExplicitSolver(built.system, model, {}, options), InputError);
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

SceneSpec latched_pair(double theta) {
  return load_scene_text(
      "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
      "[shapes.staple]\nkind = \"staple\"\ntheta = " + std::to_string(theta) +
          "\n[pair_test]\nshape = \"staple\"\npull_speed = 0.05\n[solver]\nmass_scale = 100.0\n",
      "<pair>");
}

// Bonds, contacts, friction and contact damping act in equal and opposite pairs, so the
// momentum of the free spheres changes only by the clamps' reactions; velocity Verlet makes
// this exact per step: P(n+1) - P(n) = dt/2 (R(n) + R(n+1)).
TEST(Explicit, FreeMomentumChangesOnlyThroughTheClamps) {
  const SceneSpec scene = latched_pair(90);
  BuiltScene built = build_scene(scene);
  scale_masses(built.system.spheres, scene.table("solver")->number("mass_scale"));
  Model model(built.system, model_spec(scene));
  std::vector<PrescribedGroup> groups;
  for (const GroupSpec& g : scene.groups) groups.push_back({g.name, built.groups.at(g.name), {g.velocity, g.ramp_time}});
  ExplicitSolver solver(built.system, model, groups, ExplicitOptions{});
  std::vector<char> clamped(built.system.spheres.size(), 0);
  for (const auto& g : groups)
    for (int i : g.spheres) clamped[i] = 1;
  auto free_momentum = [&] {
    Vec3 p = Vec3::Zero();
    for (std::size_t i = 0; i < clamped.size(); ++i)
      if (!clamped[i]) p += built.system.spheres.mass[i] * built.system.spheres.v[i];
    return p;
  };
  auto reactions = [&] { return Vec3(solver.reaction("clamp_A") + solver.reaction("clamp_C")); };
  Vec3 impulse = Vec3::Zero(), p0 = free_momentum(), r_prev = reactions(), scale = Vec3::Zero();
  for (int k = 0; k < 30000; ++k) {
    solver.step();
    const Vec3 r = reactions();
    impulse += 0.5 * solver.time_step() * (r_prev + r);
    scale = scale.cwiseMax((0.5 * solver.time_step() * (solver.reaction("clamp_C") - solver.reaction("clamp_A"))).cwiseAbs());
    r_prev = r;
  }
  EXPECT_GT(solver.last_stats().active_contacts, 0) << "the staples must be in contact";
  EXPECT_GT(std::abs(solver.reaction("clamp_C").x()), 0.1) << "the pull must load the clamps";
  const Vec3 change = free_momentum() - p0;
  EXPECT_LT((change - impulse).norm(), 1e-9 * 30000 * scale.norm() + 1e-15);
}

}  // namespace
}  // namespace tangle
