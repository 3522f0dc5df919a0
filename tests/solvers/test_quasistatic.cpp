// The quasi-static path on two crossing rods in contact: derivatives and projection of the
// Model-backed problem, neighbour rebuilds within an increment, the friction-lag fixed point
// and stick/slip states, option validation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <sstream>

#include "models/model.hpp"
#include "solvers/quasistatic_solver.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "models/model_spec.hpp"
#include "protocols/scene.hpp"
#include "src/scene/scene_loader.hpp"

namespace tangle {
namespace {

constexpr double d = 0.45e-3;

/// The end groups of a rod take its spheres beyond +-kEndBox from its centre [m].
constexpr double kEndBox = 4.6 * d;

/// The start of a rod scene: steel, and the shape "rod" (10 d long, circular wire of diameter d),
/// written to t with round-trip precision.
void rod_scene_header(std::ostringstream& t) {
  t.precision(17);
  t << "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
    << "[shapes.rod]\nkind = \"rod\"\nlength = " << 10 * d << "\nsphere_diameter = " << d
    << "\nsection = \"circle\"\nwire_diameter = " << d << "\n";
}

/// Rod "lower" along x at z = 0, rod "upper" along y at z = d + gap (gap < 0: overlap), each
/// 10 d long with its two end spheres in a group.
SceneSpec crossing_rods(double gap, double mu) {
  std::ostringstream t;
  rod_scene_header(t);
  const double e = kEndBox;
  t << "[[particles]]\nname = \"lower\"\nshape = \"rod\"\n"
    << "[[particles]]\nname = \"upper\"\nshape = \"rod\"\nposition = [0.0, 0.0, " << d + gap
    << "]\nrotation = [0.0, 0.0, 90.0]\n"
    << "[[groups]]\nname = \"lower_ends\"\nparticles = [\"lower\"]\nbox_min = [-1.0, -1.0, -1.0]\nbox_max = [" << -e
    << ", 1.0, 1.0]\n"
    << "[[groups]]\nname = \"lower_ends2\"\nparticles = [\"lower\"]\nbox_min = [" << e
    << ", -1.0, -1.0]\nbox_max = [1.0, 1.0, 1.0]\n"
    << "[[groups]]\nname = \"upper_ends\"\nparticles = [\"upper\"]\nbox_min = [-1.0, -1.0, -1.0]\nbox_max = [1.0, " << -e
    << ", 1.0]\n"
    << "[[groups]]\nname = \"upper_ends2\"\nparticles = [\"upper\"]\nbox_min = [-1.0, " << e
    << ", -1.0]\nbox_max = [1.0, 1.0, 1.0]\n"
    << "[contact]\nfriction = " << mu << "\n";
  return parse_scene_text(t.str(), "<crossing rods>", scene_schema());
}

struct Rig {
  SceneSpec scene;
  BuiltScene built;
  std::unique_ptr<Model> model;
  /// skin: the neighbour skin of the model's contact search [m] (0: the default, d/4).
  Rig(double gap, double mu, double skin = 0) : scene(crossing_rods(gap, mu)), built(build_scene(scene)) {
    ModelSpec spec = model_spec(scene);
    spec.skin = skin;
    model = std::make_unique<Model>(built.system, spec);
  }
  std::vector<DrivenGroup> groups(const Vec3& upper_rate) const {
    std::vector<DrivenGroup> g;
    for (const char* n : {"lower_ends", "lower_ends2"}) g.push_back({n, built.groups.at(n), Vec3::Zero()});
    for (const char* n : {"upper_ends", "upper_ends2"}) g.push_back({n, built.groups.at(n), upper_rate});
    return g;
  }
};

QuasiStaticOptions fixed_steps(double du) {
  QuasiStaticOptions o;
  o.increment = o.min_increment = o.max_increment = du;
  o.tolerance = 1e-10;
  return o;
}

/// The model problem of a pressed rig (overlap 0.08 d, mu 0.3) at its start: the driven ends
/// fixed, the contacts within d/4, the normal forces lagged there.
struct PressedRigProblem {
  Rig rig{-0.08 * d, 0.3};
  DofMask mask{rig.built.system.spheres.size()};
  std::unique_ptr<ModelProblem> problem;

  PressedRigProblem() {
    System& sys = rig.built.system;
    for (const DrivenGroup& g : rig.groups(Vec3::Zero()))
      for (int i : g.spheres) mask.fix_sphere(i);
    rig.model->begin_increment(sys.spheres);
    rig.model->lag_normal_forces(sys.spheres);
    problem = std::make_unique<ModelProblem>(sys, *rig.model, mask, default_scales(sys, *rig.model));
  }
};

TEST(QuasistaticProblem, GradientAndExactHessianMatchFiniteDifferencesAndTheProjectionIsPsd) {
  PressedRigProblem fixture;
  ModelProblem& problem = *fixture.problem;
  // Move off the start so that the friction springs are loaded.
  Eigen::VectorXd step = Eigen::VectorXd::Random(problem.size()).cwiseProduct(problem.dof_length_scales()) * 1e-3;
  problem.apply_step(step);

  Eigen::VectorXd g;
  problem.gradient(g);
  Eigen::SparseMatrix<double> H, Hx;
  problem.hessian(H);
  problem.exact_hessian(Hx);
  const Eigen::VectorXd v = Eigen::VectorXd::Random(problem.size()).cwiseProduct(problem.dof_length_scales());
  const double h = 1e-6;
  problem.save();
  problem.apply_step(h * v);
  const double ep = problem.energy();
  Eigen::VectorXd gp;
  problem.gradient(gp);
  problem.restore();
  problem.apply_step(-h * v);
  const double em = problem.energy();
  Eigen::VectorXd gm;
  problem.gradient(gm);
  problem.restore();
  EXPECT_NEAR((ep - em) / (2 * h), g.dot(v), 1e-6 * std::abs(g.dot(v)) + 1e-12);
  const Eigen::VectorXd hv = Hx * v, fd = (gp - gm) / (2 * h);
  EXPECT_LT((fd - hv).norm(), 1e-5 * hv.norm());

  // The projection only adds the removed geometric term: symmetric, PSD.
  const Eigen::MatrixXd D = Eigen::MatrixXd(H) - Eigen::MatrixXd(Hx);
  EXPECT_LT((D - D.transpose()).norm(), 1e-9 * D.norm() + 1e-12);
  EXPECT_GT(D.norm(), 0.0);  // there is a compressed contact
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(D);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * eig.eigenvalues().cwiseAbs().maxCoeff());
  EXPECT_NE(problem.describe_dof(0).find("particle lower sphere"), std::string::npos);
  EXPECT_NE(problem.describe_dof(problem.size() - 1).find("rotation z"), std::string::npos);
}

// A contact that is not in the list when the increment starts (gap > skin) is found: the free
// spheres move more than skin/2, the list is rebuilt and the increment re-solved; the result
// equals a run whose list holds every pair from the start.
// A drive of 0.3 d asked in one increment: with a skin of 0.05 d the increments are capped at the
// skin (the neighbour list is rebuilt on the way, within increments too), with a skin of 5 d it
// is one increment without rebuilds; frictionless, both reach the same equilibrium.
TEST(QuasistaticSolver, IncrementsAreCappedAtTheSkinAndNoContactIsMissed) {
  auto run = [](double skin, int* rebuilds, long* increments) {
    Rig rig(0.2 * d, 0.0, skin);
    QuasiStaticOptions o = fixed_steps(0.3 * d);
    QuasiStaticSolver solver(rig.built.system, *rig.model, rig.groups(Vec3(0, 0, -1)), o,
                             default_scales(rig.built.system, *rig.model));
    EXPECT_NEAR(solver.increment_cap(), skin, 1e-15);  // drive rate 1
    *rebuilds = 0;
    while (solver.load() < 0.3 * d * (1 - 1e-12)) {
      const IncrementRecord& r = solver.advance();
      EXPECT_LE(r.increment, skin * (1 + 1e-12));
      *rebuilds += r.rebuilds;
    }
    *increments = solver.increments();
    EXPECT_NEAR(solver.load(), 0.3 * d, 1e-12 * d);
    return -solver.reaction("upper_ends").z() - solver.reaction("upper_ends2").z();
  };
  int small_rebuilds = 0, big_rebuilds = 0;
  long small_increments = 0, big_increments = 0;
  const double f_small = run(0.05 * d, &small_rebuilds, &small_increments);
  const double f_big = run(5 * d, &big_rebuilds, &big_increments);
  EXPECT_EQ(small_increments, 6);
  EXPECT_EQ(big_increments, 1);
  EXPECT_GE(small_rebuilds, 2);
  EXPECT_EQ(big_rebuilds, 0);
  EXPECT_GT(f_big, 0.0);
  EXPECT_NEAR(f_small, f_big, 1e-6 * f_big);
}

// Pressing the rods together changes the normal force within each increment: the lag must be
// iterated (more than one solve) until it settles; sliding the upper rod sideways far beyond
// the stick limit makes the contact slip.
TEST(QuasistaticSolver, FrictionLagIsIteratedToAFixedPointAndSlidingContactsSlip) {
  Rig rig(-0.01 * d, 0.3);
  {
    QuasiStaticSolver press(rig.built.system, *rig.model, rig.groups(Vec3(0, 0, -1)), fixed_steps(0.02 * d),
                            default_scales(rig.built.system, *rig.model));
    for (int k = 0; k < 3; ++k) {
      const IncrementRecord& r = press.advance();
      EXPECT_GE(r.friction_iterations, 2);
      EXPECT_TRUE(r.friction_settled);
      EXPECT_EQ(r.stability, Stability::Stable);
    }
  }
  QuasiStaticOptions o = fixed_steps(0.05 * d);
  QuasiStaticSolver slide(rig.built.system, *rig.model, rig.groups(Vec3(1, 0, 0)), o,
                          default_scales(rig.built.system, *rig.model));
  IncrementRecord last;
  for (int k = 0; k < 6; ++k) last = slide.advance();
  EXPECT_GE(last.slip, 1);
  int slipping = 0;
  for (ContactState s : slide.contact_states()) slipping += s == ContactState::Slip;
  EXPECT_GE(slipping, 1);
  // Coulomb, contact by contact: the committed spring of a sliding contact carries mu F_n, that
  // of a sticking one less, with F_n = K_n delta^(3/2) / sqrt(d) the Hertz force of its overlap
  // (the lag settles to friction_tolerance K_n d). The reaction of the upper ends is not
  // mu F_n: the rods twist and bend, so the contact rolls part of the way.
  const std::vector<ContactState> states = slide.contact_states();
  const PairList& pairs = rig.model->pairs();
  const ContactHistory& h = rig.model->sphere_contacts()->history();
  const double kt = rig.model->friction_law().k_t, lag_tolerance = o.friction_tolerance * 1e5 * d;
  ASSERT_EQ(states.size(), pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (states[k] == ContactState::Open) continue;
    const Spheres& sp = rig.built.system.spheres;
    const double delta = d - (sp.x[pairs[k].second] - sp.x[pairs[k].first]).norm();
    ASSERT_GT(delta, 0);
    const double Fn = 1e5 * std::pow(delta, 1.5) / std::sqrt(d);
    if (states[k] == ContactState::Slip) {
      EXPECT_NEAR(kt * h.xi[k].norm(), 0.3 * Fn, lag_tolerance) << k;
    } else {
      EXPECT_LT(kt * h.xi[k].norm(), 0.3 * Fn + lag_tolerance) << k;
    }
  }
  // The free spheres are in equilibrium: the four clamps' reactions balance, up to the residual
  // the solver accepts on each sphere (tolerance times the force scale K_n d).
  Vec3 total = Vec3::Zero();
  for (const char* g : {"lower_ends", "lower_ends2", "upper_ends", "upper_ends2"}) total += slide.reaction(g);
  const double spheres = static_cast<double>(rig.built.system.spheres.size());
  EXPECT_LE(total.norm(), spheres * o.tolerance * 1e5 * d);
  EXPECT_GT(std::abs(slide.reaction("upper_ends").z()), 1e3 * spheres * o.tolerance * 1e5 * d);
}

// A contact slides at most solver.max_slip (in d) per increment: sliding the upper rod by d in
// increments of 0.5 d asked for, each accepted increment slides its contact by no more than
// 0.1 d, and the step control sizes the increments to that (about ten of them).
TEST(QuasistaticSolver, ContactSlideIsLimitedPerIncrement) {
  Rig rig(-0.01 * d, 0.3);
  {
    QuasiStaticSolver press(rig.built.system, *rig.model, rig.groups(Vec3(0, 0, -1)), fixed_steps(0.02 * d),
                            default_scales(rig.built.system, *rig.model));
    for (int k = 0; k < 3; ++k) press.advance();
  }
  QuasiStaticOptions o = fixed_steps(0.5 * d);
  o.min_increment = 1e-4 * d;
  o.max_slip = 0.1;
  QuasiStaticSolver slide(rig.built.system, *rig.model, rig.groups(Vec3(1, 0, 0)), o,
                          default_scales(rig.built.system, *rig.model));
  double largest = 0;
  int slipping = 0;
  while (slide.load() < d) {
    const IncrementRecord& r = slide.advance();
    EXPECT_LE(r.max_slide, 0.1 * d * (1 + 1e-12)) << "increment " << r.index;
    largest = std::max(largest, r.max_slide);
    slipping += r.slip > 0;
  }
  EXPECT_GT(largest, 0.05 * d);  // the limit is what sized the increments
  EXPECT_GE(slide.increments(), 10);
  EXPECT_GE(slipping, 1);
}

/// A rod of 10 d along x lying on the wall z = 0 with an overlap of 1 % of d, its two end
/// spheres in the groups "left" and "right".
SceneSpec rod_on_wall(double mu) {
  std::ostringstream t;
  rod_scene_header(t);
  const double e = kEndBox;
  t << "[[particles]]\nname = \"rod\"\nshape = \"rod\"\nposition = [0.0, 0.0, " << 0.49 * d << "]\n"
    << "[[groups]]\nname = \"left\"\nparticles = [\"rod\"]\nbox_min = [-1.0, -1.0, -1.0]\nbox_max = [" << -e
    << ", 1.0, 1.0]\n"
    << "[[groups]]\nname = \"right\"\nparticles = [\"rod\"]\nbox_min = [" << e
    << ", -1.0, -1.0]\nbox_max = [1.0, 1.0, 1.0]\n"
    << "[[walls]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"
    << "[contact]\nfriction = " << mu << "\n";
  return parse_scene_text(t.str(), "<rod on a wall>", scene_schema());
}

// The lag of the wall contacts is part of the fixed point: pressing the ends of the rod into
// the wall changes the wall normal forces of the free spheres within each increment, so the
// lag is iterated (there is no sphere-sphere contact whose change could stand in for it).
TEST(QuasistaticSolver, WallFrictionLagIsIteratedToAFixedPoint) {
  const SceneSpec scene = rod_on_wall(0.3);
  BuiltScene built = build_scene(scene);
  Model model(built.system, model_spec(scene));
  std::vector<DrivenGroup> g;
  for (const char* n : {"left", "right"}) g.push_back({n, built.groups.at(n), Vec3(0, 0, -1)});
  QuasiStaticSolver press(built.system, model, g, fixed_steps(0.005 * d), default_scales(built.system, model));
  for (int k = 0; k < 3; ++k) {
    const IncrementRecord& r = press.advance();
    EXPECT_GE(r.friction_iterations, 2) << "increment " << k + 1;
    EXPECT_TRUE(r.friction_settled);
  }
  // the lag of the last increment settled: re-lagging at the equilibrium changes no normal force
  const Eigen::VectorXd lagged = model.lagged_normal_forces();
  model.lag_normal_forces(built.system.spheres);
  EXPECT_LE((model.lagged_normal_forces() - lagged).cwiseAbs().maxCoeff(),
            1e-6 * default_scales(built.system, model).force / 0.3);
}

// The secant predictor changes where each increment's minimisation starts, not the equilibrium
// it finds: pressing the ends of a frictionless rod into a wall moves it along the same path
// with and without it, in fewer iterations with it (every increment after the first starts
// from the secant of the one before).
TEST(QuasistaticSolver, SecantPredictorFindsTheSameEquilibriaInFewerIterations) {
  // Displacements of every sphere after 6 increments, and the iterations they took.
  auto press = [](bool predictor, long* iterations) {
    const SceneSpec scene = rod_on_wall(0.0);
    BuiltScene built = build_scene(scene);
    Model model(built.system, model_spec(scene));
    std::vector<DrivenGroup> g;
    for (const char* n : {"left", "right"}) g.push_back({n, built.groups.at(n), Vec3(0, 0, -1)});
    QuasiStaticOptions o = fixed_steps(0.002 * d);
    o.predictor = predictor;
    const std::vector<Vec3> start = built.system.spheres.x;
    QuasiStaticSolver solver(built.system, model, g, o, default_scales(built.system, model));
    *iterations = 0;
    for (int k = 0; k < 6; ++k) {
      const IncrementRecord& r = solver.advance();
      EXPECT_EQ(r.stability, Stability::Stable);
      *iterations += r.iterations;
    }
    std::vector<Vec3> u = built.system.spheres.x;
    for (std::size_t i = 0; i < u.size(); ++i) u[i] -= start[i];
    return u;
  };
  long with = 0, without = 0;
  const std::vector<Vec3> u_with = press(true, &with);
  const std::vector<Vec3> u_without = press(false, &without);
  const std::size_t middle = u_with.size() / 2;  // a free sphere, pressed into the wall
  const double pressed = -u_with[middle].z();
  EXPECT_GT(pressed, 1e-3 * d);
  double diff = 0;
  for (std::size_t i = 0; i < u_with.size(); ++i) diff = std::max(diff, (u_with[i] - u_without[i]).norm());
  EXPECT_LT(diff, 1e-6 * pressed);
  EXPECT_LT(with, without);
}

// The proximal term: 1/2 k_p |x - x_ref|^2 on the sphere centres, zero at the anchor (there
// the problem is the model's), its gradient and Hessian consistent with its energy.
TEST(QuasistaticProblem, ProximalTermIsZeroAtTheAnchorAndConsistent) {
  PressedRigProblem fixture;
  ModelProblem& model = *fixture.problem;
  const double k = 3e4;  // [N/m]
  ProximalProblem prox(model, k);
  const Eigen::VectorXd u = Eigen::VectorXd::Random(model.size()).cwiseProduct(model.dof_length_scales()) * 1e-3;
  prox.apply_step(u);
  prox.set_anchor();
  Eigen::VectorXd g, gm;
  prox.gradient(g);
  model.gradient(gm);
  EXPECT_EQ((g - gm).norm(), 0.0);
  EXPECT_EQ(prox.energy(), model.energy());

  const Eigen::VectorXd step = Eigen::VectorXd::Random(model.size()).cwiseProduct(model.dof_length_scales()) * 1e-3;
  prox.apply_step(step);
  const std::vector<bool> rot = model.rotation_mask();
  double moved = 0;
  for (Eigen::Index i = 0; i < step.size(); ++i) moved += rot[i] ? 0.0 : step[i] * step[i];
  EXPECT_NEAR(prox.energy() - model.energy(), 0.5 * k * moved, 1e-9 * k * moved);
  prox.gradient(g);
  model.gradient(gm);
  for (Eigen::Index i = 0; i < step.size(); ++i) EXPECT_NEAR(g[i] - gm[i], rot[i] ? 0.0 : k * step[i], 1e-9 * k * d);
  Eigen::SparseMatrix<double> H, Hm;
  prox.exact_hessian(H);
  model.exact_hessian(Hm);
  const Eigen::MatrixXd D = Eigen::MatrixXd(H) - Eigen::MatrixXd(Hm);
  for (Eigen::Index i = 0; i < D.rows(); ++i)
    for (Eigen::Index j = 0; j < D.cols(); ++j) EXPECT_NEAR(D(i, j), i == j && !rot[i] ? k : 0.0, 1e-9 * k);
  // save/restore keeps the offset from the anchor with the state
  prox.save();
  const double e = prox.energy();
  prox.apply_step(step);
  prox.restore();
  EXPECT_EQ(prox.energy(), e);
}

TEST(QuasistaticProblem, MotionBoundHoldsTheFreeSpheresOnlyAndTheProximalProblemForwardsIt) {
  PressedRigProblem fixture;
  ModelProblem& model = *fixture.problem;
  ProximalProblem prox(model, 1.0);
  const Spheres& s = fixture.rig.built.system.spheres;
  const std::vector<Vec3> start = s.x;
  EXPECT_FALSE(model.left_region());  // no bound by default
  const double bound = 0.1 * d;
  model.set_motion_bound(start, bound);
  EXPECT_FALSE(model.left_region());
  EXPECT_FALSE(prox.left_region());
  // One free sphere moved just inside, then just outside the bound.
  const Eigen::Index dof = 0;  // first free dof: a translation of a free sphere
  int moved = -1;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (fixture.mask.is_free(kDofsPerSphere * static_cast<int>(i))) {
      moved = static_cast<int>(i);
      break;
    }
  ASSERT_GE(moved, 0);
  Eigen::VectorXd step = Eigen::VectorXd::Zero(model.size());
  step[dof] = 0.99 * bound;
  model.apply_step(step);
  EXPECT_FALSE(model.left_region());
  step[dof] = 0.02 * bound;
  model.apply_step(step);
  EXPECT_TRUE(model.left_region());
  EXPECT_TRUE(prox.left_region());
  EXPECT_NEAR((s.x[moved] - start[moved]).norm(), 1.01 * bound, 1e-12 * d);
  model.clear_motion_bound();
  EXPECT_FALSE(model.left_region());
  // A prescribed sphere far from its start does not leave the region.
  std::vector<Vec3> shifted = start;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!fixture.mask.is_free(kDofsPerSphere * static_cast<int>(i))) shifted[i] += Vec3(10 * d, 0, 0);
    else shifted[i] = s.x[i];
  model.set_motion_bound(shifted, bound);
  EXPECT_FALSE(model.left_region());
}

// A driven boundary: a rod along x clamped at its left end sphere, pressed at its right end by
// a frictionless wall driven towards -x (far below the rod's buckling load). The load force is
// the Hertz force of the wall contact, F = K_n delta^1.5 / sqrt(4 r), where the wall's travel
// lambda closes the contact and shortens the rod's bonds in series: lambda = delta + F L / EA.
TEST(QuasistaticSolver, DrivenWallPressesAClampedRodWithTheHertzForce) {
  std::ostringstream t;
  rod_scene_header(t);
  const double r = 0.5 * d, half = 5 * d;
  t << "[[particles]]\nname = \"rod\"\nshape = \"rod\"\n"
    << "[[groups]]\nname = \"clamp\"\nparticles = [\"rod\"]\nbox_min = [-1.0, -1.0, -1.0]\nbox_max = ["
    << -kEndBox << ", 1.0, 1.0]\n"
    << "[[walls]]\nname = \"driven\"\npoint = [" << half + r << ", 0.0, 0.0]\nnormal = [-1.0, 0.0, 0.0]\n"
    << "[contact]\nfriction = 0.0\n";
  const SceneSpec scene = parse_scene_text(t.str(), "<clamped rod and a wall>", scene_schema());
  BuiltScene built = build_scene(scene);
  Model model(built.system, model_spec(scene));
  double x_min = HUGE_VAL, x_max = -HUGE_VAL;
  for (const Vec3& x : built.system.spheres.x) x_min = std::min(x_min, x.x()), x_max = std::max(x_max, x.x());
  ASSERT_NEAR(x_max, half, 1e-12);
  ASSERT_EQ(built.groups.at("clamp").size(), 1u);
  const double du = 0.01 * d;
  QuasiStaticSolver press(built.system, model, {{"clamp", built.groups.at("clamp"), Vec3::Zero()}}, fixed_steps(du),
                          default_scales(built.system, model), {{"driven", 0, Vec3(-1, 0, 0)}});
  const double K_n = 1e5, EA = 200e9 * M_PI * d * d / 4, k_chain = EA / (x_max - x_min);
  auto hertz = [&](double delta) { return K_n * std::pow(delta, 1.5) / std::sqrt(4 * r); };
  for (int k = 1; k <= 10; ++k) {
    press.advance();
    const double lambda = k * du;
    double lo = 0, hi = lambda;  // delta with delta + F(delta) / k_chain = lambda
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mid + hertz(mid) / k_chain < lambda ? lo : hi) = mid;
    }
    const double F = hertz(0.5 * (lo + hi));
    EXPECT_NEAR(press.load_force(), F, 1e-6 * F) << "lambda = " << lambda / d << " d";
    EXPECT_NEAR(press.reaction("driven").x(), -F, 1e-6 * F);
  }
  EXPECT_THROW(press.reaction("no such boundary"), InvariantError);
}

TEST(QuasistaticSolver, OptionsNameTheSceneKey) {
  QuasiStaticOptions o = fixed_steps(1e-6);
  o.friction_iterations = 0;
  try {
    o.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.friction_iterations"), std::string::npos);
  }
  o = fixed_steps(1e-6);
  o.min_increment = 2e-6;
  EXPECT_THROW(o.validate(), InputError);
}

}  // namespace
}  // namespace tangle
