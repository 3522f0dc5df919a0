// The assembled Model: which terms a scene gets, hot-loop forces = minus the gradient,
// determinism, global Hessian, dof reduction, closed forms, bad input, damping, plasticity,
// boundaries.
#include <gtest/gtest.h>

#include <random>

#include "fixtures.hpp"
#include "models/damping.hpp"
#include "models/dofs.hpp"
#include "models/model.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"

namespace tangle::test {
namespace {

constexpr double kD = 0.45e-3, kR = 0.5 * kD;

/// Two particles: A straight along x on z = 0; B bent (along y, then up) crossing over A's
/// third sphere with 8 % overlap. Perturbed so that bonds are loaded.
System two_particles(bool perturb = true) {
  System sys;
  const BeamStiffness st = rectangular_section(0.48e-3, 0.43e-3);
  add_chain(sys, "A", straight(Vec3::Zero(), Vec3::UnitX(), 6, kD), kR, st);
  std::vector<Vec3> b = straight(Vec3(2 * kD, -2 * kD, 0.92 * kD), Vec3::UnitY(), 5, kD);
  b.push_back(b.back() + Vec3(0, 0, kD));
  std::vector<Quat> qb;
  for (std::size_t k = 0; k < b.size(); ++k) qb.push_back(exp_map(Vec3(0.1 * k, -0.2, 0.3)));
  add_chain(sys, "B", b, kR, st, Vec3::UnitX(), qb);
  if (perturb) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = 0; i < sys.spheres.size(); ++i) {
      sys.spheres.x[i] += 0.01 * kD * Vec3(u(rng), u(rng), u(rng));
      sys.spheres.q[i] = (exp_map(0.02 * Vec3(u(rng), u(rng), u(rng))) * sys.spheres.q[i]).normalized();
    }
  }
  return sys;
}

std::vector<std::string> names(const Model& m) { return m.term_names(); }

TEST(ModelTerms, TwoParticlesWithoutBoundaries) {
  const System sys = two_particles();
  EXPECT_EQ(names(Model(sys, bare_scene(0.3))), (std::vector<std::string>{"bond", "contact_normal", "friction"}));
}

TEST(ModelTerms, NoFrictionWhenMuIsZero) {
  const System sys = two_particles();
  EXPECT_EQ(names(Model(sys, bare_scene(0.0))), (std::vector<std::string>{"bond", "contact_normal"}));
}

TEST(ModelTerms, OneParticleWithoutSelfContactHasNoContactTerm) {
  System sys;
  add_chain(sys, "rod", straight(Vec3::Zero(), Vec3::UnitX(), 8, kD), kR, circular_section(kD));
  ModelSpec no_self = bare_scene(0.3);
  no_self.self_contact = false;
  EXPECT_EQ(names(Model(sys, no_self)), (std::vector<std::string>{"bond"}));
  // with self-contact, spheres 0 and 7 could meet
  EXPECT_EQ(names(Model(sys, bare_scene(0.3))), (std::vector<std::string>{"bond", "contact_normal", "friction"}));
  System short_rod;  // 2 spheres at spacing d: its only pair touches in the rest shape
  add_chain(short_rod, "rod", straight(Vec3::Zero(), Vec3::UnitX(), 2, kD), kR, circular_section(kD));
  EXPECT_EQ(names(Model(short_rod, bare_scene(0.3))), (std::vector<std::string>{"bond"}));
}

TEST(ModelTerms, BoundariesAndGravity) {
  const System sys = two_particles();
  ModelSpec sc = bare_scene(0.3);
  sc.walls.push_back({"floor", Vec3::Zero(), Vec3::UnitZ()});
  sc.rods.push_back({"claw", 0.0, 0.0, 0.5e-3});
  sc.gravity = Vec3(0, 0, -9.81);
  EXPECT_EQ(names(Model(sys, sc)),
            (std::vector<std::string>{"bond", "contact_normal", "friction", "gravity", "wall", "rod"}));
}

/// Scene with everything: floor under A (A's spheres sink 2 % of d), a rod touching B's last
/// sphere, gravity, friction.
ModelSpec full_scene(const System& sys) {
  ModelSpec sc = bare_scene(0.3);
  sc.walls.push_back({"floor", Vec3(0, 0, -kR + 0.02 * kD), Vec3::UnitZ()});
  const Vec3 tip = sys.spheres.x.back();
  sc.rods.push_back({"claw", tip.x() + kR + 0.5e-3 - 0.03 * kD, tip.y(), 0.5e-3});
  sc.gravity = Vec3(0, 0, -9.81);
  return sc;
}

/// History with springs inside the Coulomb cap, consistent with the current state.
void prepare_history(Model& m, const System& sys) {
  m.begin_increment(sys.spheres);
  m.lag_normal_forces(sys.spheres);
  const PairList& pairs = m.pairs();
  ContactHistory& h = m.sphere_contacts()->mutable_history();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Vec3 n = (sys.spheres.x[pairs[k].second] - sys.spheres.x[pairs[k].first]).normalized();
    h.n[k] = n;
    if (h.fn[k] <= 0) continue;
    const double xc = m.friction_law().mu * h.fn[k] / m.friction_law().k_t;
    h.xi[k] = 0.4 * xc * n.unitOrthogonal();
  }
}

/// The hot-loop forces and torques against minus the gradient: largest errors and largest
/// gradient parts over the spheres [N, N m].
struct ForceErrors {
  double fmax = 0, tmax = 0, ferr = 0, terr = 0;
};
ForceErrors force_errors(const Eigen::VectorXd& g, const std::vector<Vec3>& f, const std::vector<Vec3>& t) {
  ForceErrors e;
  for (std::size_t i = 0; i < f.size(); ++i) {
    e.fmax = std::max(e.fmax, g.segment<3>(6 * i).norm());
    e.tmax = std::max(e.tmax, g.segment<3>(6 * i + 3).norm());
    e.ferr = std::max(e.ferr, (f[i] + g.segment<3>(6 * i)).norm());
    e.terr = std::max(e.terr, (t[i] + g.segment<3>(6 * i + 3)).norm());
  }
  return e;
}

/// Model Hessian against central differences of the model gradient (plus the left-perturbation
/// correction 1/2 [g_theta]x), and the gradient against differences of the energy, at s:
/// largest errors and entries on the energy-normalised scale (translations times d).
struct DerivativeErrors {
  double hess = 0, hess_scale = 0, asymmetry = 0, grad = 0, grad_scale = 0;
};
DerivativeErrors derivative_errors(const Model& m, const Spheres& s) {
  const Eigen::MatrixXd H(m.hessian(s));
  const Eigen::VectorXd g = m.gradient(s);
  const int n = static_cast<int>(g.size());
  Eigen::MatrixXd Hfd(n, n);
  Eigen::VectorXd gfd(n);
  const double hx = 1e-7 * kD, ht = 1e-7;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
    const double step = k % 6 < 3 ? hx : ht;
    dq[k] = step;
    Spheres sp = s, sm = s;
    apply_increment(sp, dq);
    apply_increment(sm, -dq);
    Hfd.col(k) = (m.gradient(sp) - m.gradient(sm)) / (2 * step);
    gfd[k] = (m.energy(sp) - m.energy(sm)) / (2 * step);
  }
  for (int i = 0; i < n / 6; ++i) Hfd.block<3, 3>(6 * i + 3, 6 * i + 3) += 0.5 * skew(g.segment<3>(6 * i + 3));
  DerivativeErrors e;
  e.asymmetry = (H - H.transpose()).cwiseAbs().maxCoeff() / H.cwiseAbs().maxCoeff();
  for (int r = 0; r < n; ++r) {
    const double wr = r % 6 < 3 ? kD : 1.0;
    e.grad = std::max(e.grad, wr * std::abs(g[r] - gfd[r]));
    e.grad_scale = std::max(e.grad_scale, wr * std::abs(g[r]));
    for (int c = 0; c < n; ++c) {
      const double w = wr * (c % 6 < 3 ? kD : 1.0);
      e.hess = std::max(e.hess, w * std::abs(H(r, c) - Hfd(r, c)));
      e.hess_scale = std::max(e.hess_scale, w * std::abs(H(r, c)));
    }
  }
  return e;
}

TEST(ModelForces, HotLoopEqualsMinusGradient) {
  const System sys = two_particles();
  Model m(sys, full_scene(sys));
  prepare_history(m, sys);
  const ContactHistory h = m.sphere_contacts()->history();
  int loaded = 0;
  for (double fn : h.fn) loaded += fn > 0;
  ASSERT_GE(loaded, 1);
  const Eigen::VectorXd g = m.gradient(sys.spheres);
  std::vector<Vec3> f, t;
  const ForceStats stats = m.accumulate_forces(sys.spheres, 0.0, f, t);
  EXPECT_EQ(stats.active_contacts, loaded);
  const ForceErrors e = force_errors(g, f, t);
  EXPECT_GT(e.fmax, 0);
  EXPECT_LE(e.ferr, 1e-10 * e.fmax);
  EXPECT_LE(e.terr, 1e-10 * e.tmax);
  // friction springs unchanged by a zero-length step inside the cap
  const ContactHistory& he = m.sphere_contacts()->history();
  for (std::size_t k = 0; k < h.size(); ++k) EXPECT_LE((he.xi[k] - h.xi[k]).norm(), 1e-15);
}

/// Random packing of short bent chains with velocities: many contacts, friction, damping.
System packing(int chains) {
  System sys;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const BeamStiffness st = rectangular_section(0.48e-3, 0.43e-3);
  for (int c = 0; c < chains; ++c) {
    const double side = 6 * kD * std::cbrt(chains / 30.0);
    const Vec3 o(u(rng) * side, u(rng) * side, u(rng) * side);
    const Quat q = exp_map(3 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    std::vector<Vec3> pts;
    for (int k = 0; k < 8; ++k) pts.push_back(o + q * Vec3(k < 5 ? k * kD : 4 * kD, k < 5 ? 0 : (k - 4) * kD, 0));
    add_chain(sys, "c" + std::to_string(c), pts, kR, st, q * Vec3::UnitZ(), std::vector<Quat>(pts.size(), q));
  }
  std::normal_distribution<double> nrm(0, 1);
  for (std::size_t i = 0; i < sys.spheres.size(); ++i) {
    sys.spheres.v[i] = 0.01 * Vec3(nrm(rng), nrm(rng), nrm(rng));
    sys.spheres.omega[i] = 10 * Vec3(nrm(rng), nrm(rng), nrm(rng));
  }
  return sys;
}

/// Height halfway between the lowest and the highest sphere centre [m].
double mid_height(const System& sys) {
  double zmin = 1e9, zmax = -1e9;
  for (const Vec3& x : sys.spheres.x) {
    zmin = std::min(zmin, x.z());
    zmax = std::max(zmax, x.z());
  }
  return 0.5 * (zmin + zmax);
}

TEST(ModelForces, DeterministicForAGivenThreadCount) {
  const System sys = packing(600);  // above the serial threshold
  Model m(sys, bare_scene(0.3));
  const ModelState start = m.save();
  std::vector<Vec3> f[3], t[3];
  ContactHistory h[3];
  const int threads[3] = {2, 2, 1};
  int active = 0;
  for (int r = 0; r < 3; ++r) {
    m.restore(start);
    omp_set_num_threads(threads[r]);
    for (int step = 0; step < 3; ++step) active = m.accumulate_forces(sys.spheres, 1e-7, f[r], t[r]).active_contacts;
    h[r] = m.sphere_contacts()->history();
  }
  omp_set_num_threads(2);
  ASSERT_GT(active, 200);
  for (std::size_t i = 0; i < f[0].size(); ++i) {
    EXPECT_EQ(f[0][i], f[1][i]);  // bitwise
    EXPECT_EQ(t[0][i], t[1][i]);
    EXPECT_LE((f[0][i] - f[2][i]).norm(), 1e-12 * (1 + f[0][i].norm()));
  }
  for (std::size_t k = 0; k < h[0].size(); ++k) EXPECT_EQ(h[0].xi[k], h[1].xi[k]);
}

// The normal forces read for analysis are those the explicit forces press with.
TEST(ModelForces, NormalForcesOfTheContactsAreThoseOfTheLastEvaluation) {
  const System sys = packing(60);
  Model m(sys, bare_scene(0.3));
  std::vector<Vec3> f, t;
  m.accumulate_forces(sys.spheres, 1e-7, f, t);
  const SphereContactTerm& contacts = *m.sphere_contacts();
  const std::vector<double> fn = contacts.normal_forces(sys.spheres);
  ASSERT_EQ(fn.size(), contacts.pairs().size());
  int pressing = 0;
  for (std::size_t k = 0; k < fn.size(); ++k) {
    EXPECT_NEAR(fn[k], contacts.history().fn[k], 1e-12 * (1 + fn[k]));
    pressing += fn[k] > 0;
  }
  EXPECT_GT(pressing, 10);
}

TEST(ModelHessian, SameBitsForAnyThreadCount) {
  const System sys = packing(600);  // above the serial threshold
  Model m(sys, bare_scene(0.3));
  m.lag_normal_forces(sys.spheres);
  Eigen::SparseMatrix<double> H[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    m.hessian(sys.spheres, H[t]);
  }
  omp_set_num_threads(2);
  ASSERT_EQ(H[0].nonZeros(), H[1].nonZeros());
  for (Eigen::Index k = 0; k < H[0].nonZeros(); ++k) {
    ASSERT_EQ(H[0].innerIndexPtr()[k], H[1].innerIndexPtr()[k]);
    ASSERT_EQ(H[0].valuePtr()[k], H[1].valuePtr()[k]);
  }
}

TEST(ModelHessian, SymmetricAndEqualToDifferencesOfTheGradient) {
  const System sys = two_particles();
  Model m(sys, full_scene(sys));
  prepare_history(m, sys);
  // move away from the increment start so the friction potential is loaded beyond xi_0
  Spheres s = sys.spheres;
  s.x.back() += Vec3(0.002, 0.001, 0) * kD;
  const DerivativeErrors e = derivative_errors(m, s);
  EXPECT_LE(e.asymmetry, 1e-12);
  EXPECT_LE(e.hess, 1e-5 * e.hess_scale);
  EXPECT_LE(e.grad, 1e-5 * e.grad_scale);
}

TEST(ModelHessian, ReductionToFreeDofs) {
  const System sys = two_particles(false);
  Model m(sys, bare_scene(0));
  const Eigen::SparseMatrix<double> H = m.hessian(sys.spheres);
  DofMask mask(sys.spheres.size());
  mask.fix_sphere(0);
  mask.fix_dof(6 * 3 + 2);
  EXPECT_EQ(mask.free_count(), static_cast<int>(6 * sys.spheres.size()) - 7);
  const Eigen::SparseMatrix<double> Hr = mask.restrict(H);
  const Eigen::MatrixXd Hd(H), Hrd(Hr);
  for (int r = 0; r < mask.free_count(); ++r)
    for (int c = 0; c < mask.free_count(); ++c) EXPECT_EQ(Hrd(r, c), Hd(mask.free_dofs()[r], mask.free_dofs()[c]));
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(H.rows(), 1, 2);
  const Eigen::VectorXd back = mask.expand(mask.restrict(v));
  for (int d = 0; d < H.rows(); ++d) EXPECT_EQ(back[d], mask.is_free(d) ? v[d] : 0.0);
}

// Two spheres of diameters d_a, d_b at overlap delta along n: the force and energy of each law
// with d_eff = 2 d_a d_b / (d_a + d_b), written here (= d for equal spheres).
TEST(ModelClosedForms, HertzAndHookePairsOfEqualAndUnequalSpheres) {
  for (double db : {kD, 3 * kD}) {
    SCOPED_TRACE(db / kD);
    System sys;
    add_chain(sys, "a", {Vec3::Zero()}, kR, circular_section(kD));
    const double delta = 0.03 * kD, d_eff = 2 * kD * db / (kD + db);
    const Vec3 n = Vec3(1, 2, 2) / 3;
    add_chain(sys, "b", {(kR + 0.5 * db - delta) * n}, 0.5 * db, circular_section(kD));
    for (const std::string law : {"hertz", "hooke"}) {
      ModelSpec sc = bare_scene(0);
      sc.law = law;
      sc.normal_stiffness = 1e5;
      sc.restitution = 1;
      Model m(sys, sc);
      ASSERT_EQ(m.pairs(), (PairList{{0, 1}}));
      std::vector<Vec3> f, t;
      m.accumulate_forces(sys.spheres, 1e-7, f, t);
      const bool hertz = law == "hertz";
      const double F = hertz ? 1e5 * std::pow(delta, 1.5) / std::sqrt(d_eff) : 1e5 * delta;
      EXPECT_NEAR((f[1] - F * n).norm(), 0, 1e-12 * F);
      EXPECT_NEAR((f[0] + F * n).norm(), 0, 1e-12 * F);
      EXPECT_EQ(t[0].norm() + t[1].norm(), 0.0);  // along the line of centres
      const double E = hertz ? 0.4 * 1e5 * std::pow(delta, 2.5) / std::sqrt(d_eff) : 0.5 * 1e5 * delta * delta;
      EXPECT_NEAR(m.energy(sys.spheres), E, 1e-12 * E);
    }
  }
}

TEST(ModelDamping, NormalDampingFromRestitution) {
  System sys;
  add_chain(sys, "a", {Vec3::Zero()}, kR, circular_section(kD), Vec3::UnitZ(), {}, 2e-6);
  const double delta = 0.02 * kD;
  add_chain(sys, "b", {Vec3(0, 0, kD - delta)}, kR, circular_section(kD), Vec3::UnitZ(), {}, 1e-6);
  sys.spheres.v[1] = Vec3(0.3, 0, -0.1);  // approaching at 0.1 m/s (tangential part not damped)
  ModelSpec sc = bare_scene(0);
  sc.restitution = 0.5;
  Model m(sys, sc);
  ASSERT_TRUE(m.has_damping());
  std::vector<Vec3> f, t;
  m.accumulate_forces(sys.spheres, 1e-7, f, t);
  const double l = std::log(0.5), beta = -l / std::sqrt(M_PI * M_PI + l * l);
  const double m_eff = 2e-6 * 1e-6 / 3e-6, Sn = 1.5 * 1e5 * std::sqrt(delta / kD);
  const double c = 2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(m_eff * Sn);
  const double Fel = 1e5 * std::pow(delta, 1.5) / std::sqrt(kD);
  EXPECT_NEAR(f[1].z(), Fel + c * 0.1, 1e-12 * Fel);
  EXPECT_NEAR(f[1].x(), 0, 1e-15);
  EXPECT_NEAR(normal_damping_coefficient(normal_law("hooke", 1e5), beta, delta, kD, m_eff),
              2 * beta * std::sqrt(m_eff * 1e5), 1e-15);
  EXPECT_DOUBLE_EQ(damping_ratio_from_restitution(1.0), 0.0);
  EXPECT_DOUBLE_EQ(damping_ratio_from_restitution(0.0), 1.0);
}

TEST(ModelPlasticity, HingeMomentSaturatesAndLeavesPermanentSet) {
  System sys;
  BeamStiffness st = circular_section(kD);
  const double My = 2e-3;
  st.yield_moment = My;
  add_chain(sys, "hinge", straight(Vec3::Zero(), Vec3::UnitX(), 2, kD), kR, st);
  Model m(sys, bare_scene(0));
  const double kb = sys.bonds[0].k_b1, phi_y = My / kb;
  Spheres s = sys.spheres;
  std::vector<Vec3> f, t;
  const Bond& b = sys.bonds[0];
  auto moment_at = [&](double phi) {  // bending moment k_b (psi - psi_p).e1 after the step
    s.q[1] = exp_map(phi * Vec3::UnitZ());
    m.accumulate_forces(s, 1e-7, f, t);
    return kb * (bond_rotation(b, s.q[0], s.q[1]) - m.plastic_rotations()[0]).dot(b.e1);
  };
  double peak = 0;
  for (int k = 1; k <= 60; ++k) peak = std::max(peak, std::abs(moment_at(3 * phi_y * k / 60)));
  EXPECT_NEAR(peak, My, 1e-9 * My);
  const double set = m.plastic_rotations()[0].norm();
  EXPECT_NEAR(set, 2 * phi_y, 1e-6 * phi_y);
  for (int k = 1; k <= 20; ++k) moment_at(3 * phi_y - (phi_y * k / 20));  // elastic unloading
  EXPECT_NEAR(moment_at(2 * phi_y), 0, 1e-9 * My);
}

TEST(ModelBadInput, ZeroRadiusNamesParticleAndSphere) {
  System sys = two_particles(false);
  sys.spheres.radius[8] = 0;
  try {
    Model m(sys, bare_scene());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 'B'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sphere 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos) << e.what();
  }
}

TEST(ModelBadInput, ZeroRestLength) {
  System sys = two_particles(false);
  sys.bonds[3].r0 = 0;
  try {
    Model m(sys, bare_scene());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 'A'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rest length"), std::string::npos) << e.what();
  }
}

TEST(ModelInvariants, NonFiniteStateDuringARunIsAnInvariantFailure) {
  System sys = two_particles(false);
  Model m(sys, bare_scene());
  Spheres s = sys.spheres;
  s.x[4].y() = std::nan("");
  try {
    m.gradient(s);
    FAIL() << "no error";
  } catch (const InvariantError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 'A' (#0), sphere 4"), std::string::npos) << e.what();
  }
  System bad = two_particles(false);
  bad.spheres.q[9] = Quat(std::nan(""), 0, 0, 0);
  EXPECT_THROW(Model(bad, bare_scene()), InputError);
}

}  // namespace
}  // namespace tangle::test

namespace tangle::test {
namespace {

TEST(ContactHistoryTest, RebindCarriesHistoryOfSurvivingPairs) {
  ContactHistory h;
  h.rebind({{0, 1}, {2, 5}, {3, 4}});
  h.xi[1] = Vec3(1, 2, 3);
  h.fn[1] = 0.5;
  h.n[1] = Vec3::UnitZ();
  h.xi[2] = Vec3(4, 5, 6);
  h.rebind({{2, 5}, {1, 7}});
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h.xi[0], Vec3(1, 2, 3));
  EXPECT_EQ(h.fn[0], 0.5);
  EXPECT_EQ(h.n[0], Vec3::UnitZ());
  EXPECT_EQ(h.xi[1], Vec3::Zero());
  EXPECT_EQ(h.fn[1], 0.0);
}

TEST(ModelBoundaries, MovingAndRemovingAWall) {
  System sys;
  add_chain(sys, "ball", {Vec3(0, 0, kR)}, kR, circular_section(kD));
  ModelSpec sc = bare_scene(0);
  sc.walls.push_back({"floor", Vec3::Zero(), Vec3::UnitZ()});
  Model m(sys, sc);
  EXPECT_EQ(m.energy(sys.spheres), 0.0);  // touching, no overlap
  Boundary& floor = *m.boundary_contacts()->boundaries()[0];
  floor.translate(Vec3(0, 0, 0.01 * kD));  // the floor rises: overlap 1 % of d
  const double delta = 0.01 * kD;
  EXPECT_NEAR(m.gradient(sys.spheres)[2], -1e5 * std::pow(delta, 1.5) / std::sqrt(2 * kD), 1e-15);
  floor.active = false;
  EXPECT_EQ(m.gradient(sys.spheres).norm(), 0.0);
}

TEST(BondOutput, AxialForce) {
  System sys;
  add_chain(sys, "rod", straight(Vec3::Zero(), Vec3::UnitX(), 2, kD), kR, circular_section(kD));
  const Bond& b = sys.bonds[0];
  EXPECT_NEAR(bond_axial_force(b, Vec3::Zero(), Vec3(1.001 * kD, 0, 0)), b.k_r * 0.001 * kD, 1e-9 * b.k_r * kD);
}

}  // namespace
}  // namespace tangle::test

// ---- friction on walls and rods -------------------------------------------------------------

namespace tangle::test {
namespace {

System one_sphere(const Vec3& x, double mass = 1e-6) {
  System sys;
  add_chain(sys, "ball", {x}, kR, circular_section(kD), Vec3::UnitZ(), {}, mass);
  return sys;
}

TEST(ModelTerms, FrictionOnBoundariesIsListedOnce) {
  const System sys = one_sphere(Vec3(0, 0, kR));
  ModelSpec sc = bare_scene(0.3);
  sc.walls.push_back({"floor", Vec3::Zero(), Vec3::UnitZ()});
  EXPECT_EQ(names(Model(sys, sc)), (std::vector<std::string>{"friction", "wall"}));
  sc.rods.push_back({"claw", 0.0, 0.0, 0.5e-3});
  EXPECT_EQ(names(Model(sys, sc)), (std::vector<std::string>{"friction", "wall", "rod"}));
  sc.walls.clear();
  EXPECT_EQ(names(Model(sys, sc)), (std::vector<std::string>{"friction", "rod"}));
  sc.friction = 0;
  EXPECT_EQ(names(Model(sys, sc)), (std::vector<std::string>{"rod"}));
  EXPECT_EQ(names(Model(sys, bare_scene(0.3))), (std::vector<std::string>{}));  // nothing to touch
}

TEST(ModelBoundaries, CandidatesAreTheSpheresWithinTheSkinOfABoundary) {
  // Boundary contacts are kept per candidate (sphere, boundary) within the skin, not for every
  // sphere and boundary: a plane through the middle of a packing touches a thin layer of it.
  const System sys = packing(300);
  ModelSpec sc = bare_scene(0.3);
  sc.walls.push_back({"cut", Vec3(0, 0, mid_height(sys)), Vec3::UnitZ()});
  sc.walls.push_back({"far", Vec3(0, 0, mid_height(sys) - 1.0), Vec3::UnitZ()});  // touches nothing
  const Model m(sys, sc);
  const BoundaryTerm& b = *m.boundary_contacts();
  std::size_t within = 0;
  for (std::size_t i = 0; i < sys.spheres.size(); ++i) {
    const bool near = b.boundaries()[0]->overlap(sys.spheres.x[i], kR) > -m.skin();
    within += near;
    EXPECT_EQ(b.contact(static_cast<int>(i), 0) != nullptr, near) << i;
    EXPECT_EQ(b.contact(static_cast<int>(i), 1), nullptr) << i;
  }
  EXPECT_EQ(b.candidate_count(), within);
  EXPECT_GT(within, 0u);
  EXPECT_LT(within, sys.spheres.size());  // of 2 x the sphere count (sphere, boundary) pairs
}

TEST(ModelBoundaries, ARodGrownUpToASphereAtRestTouchesIt) {
  // Nothing moves but the rod's radius: the contacts must be searched again for it.
  const double rho = 2e-3;
  const System sys = one_sphere(Vec3(rho, 0, 1e-3));
  ModelSpec sc = bare_scene(0.3);
  sc.rods.push_back({"claw", 0.0, 0.0, 0.1e-3});
  Model m(sys, sc);
  m.update_contacts(sys.spheres);
  EXPECT_EQ(m.boundary_contacts()->candidate_count(), 0u);
  const double delta = 0.01 * kD, radius = rho - kR + delta;
  dynamic_cast<Rod&>(*m.boundary_contacts()->boundaries()[0]).set_radius(radius);
  m.update_contacts(sys.spheres);
  ASSERT_EQ(m.boundary_contacts()->candidate_count(), 1u);
  EXPECT_NEAR(m.gradient(sys.spheres)[0], -1e5 * std::pow(delta, 1.5) / std::sqrt(effective_diameter(kR, radius)),
              1e-12);
}

/// Every loaded sphere-boundary candidate gets a spring of `fraction` xi_c along a tangent, with
/// the current normal (so a zero-length explicit step leaves it unchanged).
void load_boundary_springs(Model& m, const Spheres& s, double fraction) {
  BoundaryTerm& b = *m.boundary_contacts();
  for (std::size_t c = 0; c < b.candidate_count(); ++c) {
    BoundaryContactHistory& h = b.mutable_history(c);
    if (!(h.fn > 0)) continue;
    const int i = b.candidate_sphere(c);
    const BoundaryContact contact = b.boundaries()[b.candidate_boundary(c)]->contact(s.x[i], s.radius[i]);
    const Vec3 t = (contact.n.unitOrthogonal() + 0.5 * contact.n.cross(contact.n.unitOrthogonal())).normalized();
    h.xi = fraction * m.friction_law().mu * h.fn / m.friction_law().k_t * t;
    h.n = contact.n;
  }
}

/// Loaded candidates of boundary `boundary`.
int loaded(const BoundaryTerm& b, std::size_t boundary) {
  int count = 0;
  for (std::size_t c = 0; c < b.candidate_count(); ++c) count += b.candidate_boundary(c) == boundary && b.history(c).fn > 0;
  return count;
}

TEST(ModelForces, HotLoopEqualsMinusGradientWithBoundaryFriction) {
  const System sys = two_particles();
  Model m(sys, full_scene(sys));
  prepare_history(m, sys);
  load_boundary_springs(m, sys.spheres, 0.6);
  const BoundaryTerm& b = *m.boundary_contacts();
  ASSERT_GE(loaded(b, 0), 3);
  ASSERT_GE(loaded(b, 1), 1);
  std::vector<BoundaryContactHistory> before;
  for (std::size_t c = 0; c < b.candidate_count(); ++c) before.push_back(b.history(c));
  const Eigen::VectorXd g = m.gradient(sys.spheres);
  std::vector<Vec3> f, t;
  m.accumulate_forces(sys.spheres, 0.0, f, t);
  const ForceErrors e = force_errors(g, f, t);
  EXPECT_GT(e.tmax, 0);
  EXPECT_LE(e.ferr, 1e-10 * e.fmax);
  EXPECT_LE(e.terr, 1e-10 * e.tmax);
  // the boundary springs alone make torques on spheres without sphere-sphere contact
  const int tip = static_cast<int>(sys.spheres.size()) - 1;  // on the rod only
  EXPECT_GT(t[tip].norm(), 0.1 * e.tmax);
  for (std::size_t c = 0; c < before.size(); ++c) EXPECT_LE((b.history(c).xi - before[c].xi).norm(), 1e-15);
  // each boundary's reaction is the sum of its contact forces on the spheres: with the spheres
  // as they are, the wall's and the rod's reactions add up to the net boundary force
  Vec3 boundary_force = Vec3::Zero();  // bonds and pairs cancel; the weight does not
  for (std::size_t i = 0; i < f.size(); ++i) boundary_force += f[i] - sys.spheres.mass[i] * Vec3(0, 0, -9.81);
  EXPECT_LE((b.reaction(0) + b.reaction(1) - boundary_force).norm(), 1e-12 * e.fmax);
  EXPECT_GT(b.reaction(1).norm(), 0);
}

TEST(ModelHessian, BoundaryFrictionMatchesDifferencesOfTheGradientAndEnergy) {
  const System sys = two_particles();
  Model m(sys, full_scene(sys));
  prepare_history(m, sys);
  load_boundary_springs(m, sys.spheres, 0.9);
  // the floor moves and the spheres slide and roll: some boundary contacts slip
  BoundaryTerm& b = *m.boundary_contacts();
  const std::unique_ptr<Boundary> floor_start = b.boundaries()[0]->clone();
  b.boundaries()[0]->translate(Vec3(1.0, -0.5, 0) * 2e-3 * kD);
  b.boundaries()[1]->translate(Vec3(0, 1e-3 * kD, 0));
  Spheres s = sys.spheres;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] += Vec3(0.3 * std::sin(double(i)), 0.2 * std::cos(3.0 * i), 0) * 1e-3 * kD;
    s.q[i] = (exp_map(Vec3(0, 2e-3 * std::sin(2.0 * i), 1e-3)) * s.q[i]).normalized();
  }
  int slipping = 0;  // wall contacts on the sliding branch of the Huber potential
  for (std::size_t c = 0; c < b.candidate_count(); ++c) {
    const BoundaryContactHistory& h = b.history(c);
    if (b.candidate_boundary(c) != 0 || !(h.fn > 0)) continue;
    const int i = b.candidate_sphere(c);
    const FrictionIncrement f = friction_boundary_increment(m.friction_law(), floor_start->contact(sys.spheres.x[i], kR),
                                                            sys.spheres.x[i], sys.spheres.q[i], kR, h.xi, h.fn);
    slipping += friction_qs_slipping(f, b.boundaries()[0]->position(), Quat::Identity(), s.x[i], s.q[i]);
  }
  EXPECT_GT(slipping, 0);
  const DerivativeErrors e = derivative_errors(m, s);
  EXPECT_LE(e.asymmetry, 1e-12);
  EXPECT_LE(e.hess, 1e-5 * e.hess_scale);
  EXPECT_LE(e.grad, 1e-5 * e.grad_scale);
}

TEST(ModelBoundaries, ExplicitWallFrictionLoadsCapsAndResets) {
  const double delta = 0.02 * kD;
  System sys = one_sphere(Vec3(0, 0, kR - delta));
  ModelSpec sc = bare_scene(0.3);
  sc.restitution = 1;
  sc.walls.push_back({"floor", Vec3::Zero(), Vec3::UnitZ()});
  Model m(sys, sc);
  Boundary& floor = *m.boundary_contacts()->boundaries()[0];
  Spheres& s = sys.spheres;
  const double Fn = 1e5 * std::pow(delta, 1.5) / std::sqrt(2 * kD), kt = m.friction_law().k_t;
  const double xc = 0.3 * Fn / kt, dt = 1e-6, v = 0.1 * xc / dt;  // 10 steps to the cap
  s.v[0] = Vec3(v, 0, 0);
  std::vector<Vec3> f, t;
  m.accumulate_forces(s, dt, f, t);
  EXPECT_NEAR(f[0].x(), -kt * v * dt, 1e-12 * Fn);  // the spring resists the slide
  EXPECT_NEAR(f[0].z(), Fn, 1e-12 * Fn);
  // torque of the friction force at the contact point, (r - delta/2) below the centre: it
  // spins the sphere up towards rolling forward (omega along +y)
  EXPECT_NEAR(t[0].y(), (kR - 0.5 * delta) * kt * v * dt, 1e-12 * Fn * kR);
  EXPECT_NEAR((m.boundary_contacts()->reaction(0) - f[0]).norm(), 0, 1e-15 * Fn);
  for (int k = 0; k < 20; ++k) m.accumulate_forces(s, dt, f, t);
  EXPECT_NEAR(f[0].x(), -0.3 * Fn, 1e-12 * Fn);  // capped
  // a wall carried along with the sphere: no slip, the spring stays at the cap
  floor.velocity = s.v[0];
  m.accumulate_forces(s, dt, f, t);
  EXPECT_NEAR(f[0].x(), -0.3 * Fn, 1e-12 * Fn);
  // rolling without slip on the moving wall: omega x rho cancels v - v_wall
  floor.velocity.setZero();
  s.omega[0] = Vec3(0, v / (kR - 0.5 * delta), 0);
  m.accumulate_forces(s, dt, f, t);
  EXPECT_NEAR(f[0].x(), -0.3 * Fn, 1e-12 * Fn);
  // contact opens: history reset
  s.x[0].z() = kR + 0.01 * kD;
  m.accumulate_forces(s, dt, f, t);
  EXPECT_EQ(f[0].norm(), 0.0);
  ASSERT_NE(m.boundary_contacts()->contact(0, 0), nullptr);
  EXPECT_EQ(m.boundary_contacts()->contact(0, 0)->xi, Vec3::Zero());
  EXPECT_EQ(m.boundary_contacts()->contact(0, 0)->fn, 0.0);
}

TEST(ModelBoundaries, AppendedWallKeepsTheFrictionHistoryOfTheOthers) {
  System sys = one_sphere(Vec3(0, 0, kR - 0.02 * kD));
  ModelSpec sc = bare_scene(0.3);
  sc.walls.push_back({"floor", Vec3::Zero(), Vec3::UnitZ()});
  Model m(sys, sc);
  Spheres& s = sys.spheres;
  s.v[0] = Vec3(1e-3, 0, 0);
  std::vector<Vec3> f, t;
  for (int k = 0; k < 3; ++k) m.accumulate_forces(s, 1e-7, f, t);
  const Vec3 xi = m.boundary_contacts()->contact(0, 0)->xi;
  ASSERT_GT(xi.norm(), 0);
  m.add_boundary(std::make_unique<Wall>("side", Vec3(-kR + 0.01 * kD, 0, 0), Vec3::UnitX()));  // touching too
  EXPECT_TRUE(m.update_contacts(s));
  s.v[0].setZero();
  m.accumulate_forces(s, 1e-7, f, t);
  const BoundaryTerm& b = *m.boundary_contacts();
  ASSERT_EQ(b.boundaries().size(), 2u);
  EXPECT_EQ(b.contact(0, 0)->xi, xi);
  EXPECT_EQ(b.contact(0, 1)->xi, Vec3::Zero());
  EXPECT_GT(b.contact(0, 1)->fn, 0);
}

TEST(ModelBoundaries, QuasiStaticRodFrictionCommitsTheReturnMappedSpring) {
  const Rod c("claw", 0.0, 0.0, 0.5e-3);
  const double delta = 0.03 * kD;
  System sys = one_sphere(Vec3(kR + c.radius() - delta, 0, 1e-3));
  ModelSpec sc = bare_scene(0.3);
  sc.rods.push_back({"claw", 0.0, 0.0, 0.5e-3});
  Model m(sys, sc);
  const BoundaryTerm& b = *m.boundary_contacts();
  m.begin_increment(sys.spheres);
  const Eigen::VectorXd unlagged = m.lagged_normal_forces();
  m.lag_normal_forces(sys.spheres);
  const double Fn = 1e5 * std::pow(delta, 1.5) / std::sqrt(2 * kD * 2 * c.radius() / (kD + 2 * c.radius()));
  ASSERT_NEAR(b.contact(0, 0)->fn, Fn, 1e-12 * Fn);
  EXPECT_NEAR((m.lagged_normal_forces() - unlagged).cwiseAbs().maxCoeff(), Fn, 1e-12 * Fn);  // from 0
  const Eigen::VectorXd lagged = m.lagged_normal_forces();
  m.lag_normal_forces(sys.spheres);
  EXPECT_EQ((m.lagged_normal_forces() - lagged).cwiseAbs().maxCoeff(), 0.0);  // settled
  const double xc = 0.3 * Fn / m.friction_law().k_t;
  // the sphere is pushed 3 xi_c up along the rod: slips, the committed spring sits at the cap
  Spheres s = sys.spheres;
  s.x[0].z() += 3 * xc;
  const Eigen::VectorXd g = m.gradient(s);
  EXPECT_NEAR(g[2], 0.3 * Fn, 1e-9 * Fn);  // friction resists: dE/dz = +mu F_n
  m.commit_increment(s);
  EXPECT_NEAR(b.contact(0, 0)->xi.z(), xc, 1e-9 * xc);
  // next increment: the rod moves with the sphere in y (no normal change), nothing slips
  const Eigen::VectorXd g0 = m.gradient(s);
  m.boundary_contacts()->boundaries()[0]->translate(Vec3(0, 0.5 * xc, 0));
  s.x[0].y() += 0.5 * xc;
  const Eigen::VectorXd g1 = m.gradient(s);
  EXPECT_NEAR((g1 - g0).head<3>().norm(), 0, 1e-9 * Fn);
  // lifted off: the commit resets it
  s.x[0].x() += 2 * delta;
  m.lag_normal_forces(s);
  m.commit_increment(s);
  EXPECT_EQ(b.contact(0, 0)->xi, Vec3::Zero());
}

/// A sphere beside a rod (above its end) and under the end of a rod (RodSpec::bottom) at overlap
/// delta: the Hertz force of a sphere of the rod's diameter D, F_n = K_n delta^(3/2) / sqrt(d_eff),
/// d_eff = 2 d D / (d + D), along the horizontal normal from the axis on the side and along
/// (x - p_t) / |x - p_t| from the tip p_t under the end; and E = 2/5 K_n delta^(5/2) / sqrt(d_eff).
TEST(ModelClosedForms, SphereBesideARodAndUnderItsEnd) {
  const double R = 0.5e-3, delta = 0.03 * kD;
  const Vec3 tip(1e-3, -2e-3, 4e-3);
  const double d_eff = 2 * kD * (2 * R) / (kD + 2 * R);
  const double F = 1e5 * std::pow(delta, 1.5) / std::sqrt(d_eff);
  const double E = 0.4 * 1e5 * std::pow(delta, 2.5) / std::sqrt(d_eff);
  const Vec3 straight_down(0, 0, -1), slanted = Vec3(0.3, -0.4, -0.8).normalized(),
             near_the_side = Vec3(1, 1, -0.1).normalized(), beside = Vec3(0.6, -0.8, 0);
  for (const Vec3& n : {straight_down, slanted, near_the_side, beside}) {
    SCOPED_TRACE(n.transpose());
    const Vec3 from = n.z() == 0 ? tip + Vec3(0, 0, 2 * kD) : tip;  // the side: above the end
    const System sys = one_sphere(from + (kR + R - delta) * n);
    ModelSpec sc = bare_scene(0);
    sc.normal_stiffness = 1e5;
    sc.restitution = 1;
    sc.rods.push_back({"claw", tip.x(), tip.y(), R, tip.z()});
    Model m(sys, sc);
    std::vector<Vec3> f, t;
    m.accumulate_forces(sys.spheres, 1e-7, f, t);
    EXPECT_NEAR((f[0] - F * n).norm(), 0, 1e-12 * F);
    EXPECT_NEAR((m.gradient(sys.spheres).head<3>() + F * n).norm(), 0, 1e-12 * F);
    EXPECT_NEAR(m.energy(sys.spheres), E, 1e-12 * E);
  }
}

/// Where the end meets the side, at the height of the tip, the overlap and the normal are
/// continuous: below it by eps, |x - p_t| = sqrt(rho^2 + eps^2) and n tilts by atan(eps / rho);
/// dn/dx gains the end's curvature along z, e_z e_z^T / rho.
TEST(ModelClosedForms, RodEndMeetsTheSideContinuously) {
  const Rod rod("claw", 1e-3, -2e-3, 0.5e-3, 4e-3);
  const double rho = kR + rod.radius() - 0.03 * kD;
  const Vec3 at_tip_height = rod.position() + rho * Vec3(0.6, 0.8, 0);
  const BoundaryContact side = rod.contact(at_tip_height, kR);
  EXPECT_NEAR(side.delta, 0.03 * kD, 1e-15);
  EXPECT_EQ(side.projector(2, 2), 0.0);  // the side
  const Mat3 ez = Vec3::UnitZ() * Vec3::UnitZ().transpose();
  for (double eps : {1e-2 * kD, 1e-4 * kD, 1e-6 * kD}) {
    SCOPED_TRACE(eps);
    const Vec3 below = at_tip_height - eps * Vec3::UnitZ();
    const BoundaryContact end = rod.contact(below, kR);
    EXPECT_EQ(end.projector, Mat3::Identity());  // the end
    EXPECT_NEAR(side.delta - end.delta, std::hypot(rho, eps) - rho, 1e-15);
    EXPECT_NEAR((end.n - side.n).norm(), 2 * std::sin(0.5 * std::atan(eps / rho)), 1e-12);
    EXPECT_NEAR((rod.normal_derivative(below) - rod.normal_derivative(at_tip_height) - ez / rho).norm(), 0,
                3 * eps / (rho * rho));
  }
}

/// A rod with an end lowered onto a sphere: moved down by more than half the skin, its
/// contacts are searched again and the sphere under it becomes a candidate. Moving a rod
/// without end along its axis changes nothing.
TEST(ModelBoundaries, LoweredRodEndIsSearchedAgain) {
  const System sys = one_sphere(Vec3(0, 0, 0));
  ModelSpec sc = bare_scene(0.3);
  const double R = 0.5e-3, skin = 0.25 * kD;
  sc.rods.push_back({"claw", 0.0, 0.0, R, kR + R + 1.5 * skin});
  sc.rods.push_back({"beside", 3 * kD + R, 0.0, R});
  Model m(sys, sc);
  ASSERT_EQ(m.skin(), skin);
  BoundaryTerm& b = *m.boundary_contacts();
  EXPECT_EQ(b.candidate_count(), 0u);
  b.boundaries()[1]->translate(Vec3(0, 0, -10 * skin));
  EXPECT_FALSE(b.contacts_stale(sys.spheres));
  b.boundaries()[0]->translate(Vec3(0, 0, -0.4 * skin));
  EXPECT_FALSE(b.contacts_stale(sys.spheres));
  b.boundaries()[0]->translate(Vec3(0, 0, -0.2 * skin));
  ASSERT_TRUE(b.contacts_stale(sys.spheres));
  b.find_contacts(sys.spheres);
  EXPECT_NE(b.contact(0, 0), nullptr);
  EXPECT_EQ(b.contact(0, 1), nullptr);
}

/// rods[].bottom: the height of the tip, absent for a rod without end.
TEST(ModelBoundaries, RodBottomFromTheScene) {
  const SceneSpec s = load_scene_text(R"(
[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850
[shapes.staple]
kind = "staple"
[[particles]]
shape = "staple"
[[rods]]
x = 0.05
y = 0
bottom = 2e-3
[[rods]]
x = -0.05
y = 0
[solver]
duration = 1e-3
)",
                                      "s.toml");
  const ModelSpec spec = model_spec(s);
  ASSERT_EQ(spec.rods.size(), 2u);
  EXPECT_EQ(spec.rods[0].bottom, 2e-3);
  EXPECT_EQ(spec.rods[1].bottom, -std::numeric_limits<double>::infinity());
}

TEST(ModelForces, BoundaryFrictionDeterministicForAGivenThreadCount) {
  const System sys = packing(600);
  ModelSpec sc = bare_scene(0.3);
  sc.walls.push_back({"cut", Vec3(0, 0, mid_height(sys)), Vec3(0.1, 0.2, 1.0).normalized()});
  sc.rods.push_back({"claw", sys.spheres.x[0].x(), sys.spheres.x[0].y(), 1e-3});
  std::vector<Vec3> f[3], t[3];
  std::vector<std::vector<Vec3>> springs(3);
  const int threads[3] = {2, 2, 1};
  int wall_loaded = 0, rod_loaded = 0;
  for (int r = 0; r < 3; ++r) {
    Model m(sys, sc);
    omp_set_num_threads(threads[r]);
    for (int step = 0; step < 3; ++step) m.accumulate_forces(sys.spheres, 1e-7, f[r], t[r]);
    const BoundaryTerm& b = *m.boundary_contacts();
    for (std::size_t c = 0; c < b.candidate_count(); ++c) springs[r].push_back(b.history(c).xi);
    wall_loaded = loaded(b, 0);
    rod_loaded = loaded(b, 1);
  }
  omp_set_num_threads(2);
  ASSERT_GT(wall_loaded, 50);
  ASSERT_GT(rod_loaded, 0);
  for (std::size_t i = 0; i < f[0].size(); ++i) {
    EXPECT_EQ(f[0][i], f[1][i]);
    EXPECT_EQ(t[0][i], t[1][i]);
    EXPECT_LE((f[0][i] - f[2][i]).norm(), 1e-12 * (1 + f[0][i].norm()));
  }
  EXPECT_EQ(springs[0], springs[1]);
  EXPECT_EQ(springs[0], springs[2]);  // per-sphere candidates: the same for any thread count
}

}  // namespace
}  // namespace tangle::test

namespace tangle::test {
namespace {

// Quasi-static form on a tilted plane (Hooke, rotations held fixed, as a quasi-static solver
// would with the sphere's rotation prescribed): with F_n lagged at m g cos(alpha), the energy
// is quadratic in the translation while the contact sticks, and one Newton step lands on the
// equilibrium whose spring carries the tangential weight, k_t xi = m g sin(alpha) (to 1e-9).
// Above atan(mu) the Huber branch leaves a net downhill force m g (sin - mu cos) at any slide
// beyond the cap: no equilibrium.
TEST(ModelQuasiStatic, SphereOnATiltedWallSticksBelowTheFrictionAngle) {
  const double mass = 1e-6, g = 9.81, mu = 0.3;
  for (double alpha : {std::atan(mu) - 2 * M_PI / 180, std::atan(mu) + 2 * M_PI / 180}) {
    const Vec3 m_n(std::sin(alpha), 0, std::cos(alpha)), downhill(std::cos(alpha), 0, -std::sin(alpha));
    ModelSpec sc = bare_scene(mu);
    sc.law = "hooke";
    sc.normal_stiffness = 1e3;
    sc.gravity = Vec3(0, 0, -g);
    sc.walls.push_back({"ramp", Vec3::Zero(), m_n});
    const double Fn = mass * g * std::cos(alpha);
    System sys = one_sphere((kR - Fn / 1e3) * m_n, mass);
    Model model(sys, sc);
    model.begin_increment(sys.spheres);
    model.lag_normal_forces(sys.spheres);
    const BoundaryTerm& wall = *model.boundary_contacts();
    ASSERT_NEAR(wall.contact(0, 0)->fn, Fn, 1e-9 * Fn);
    const double kt = model.friction_law().k_t, xc = mu * Fn / kt;
    Spheres s = sys.spheres;
    if (std::tan(alpha) < mu) {
      for (int it = 0; it < 3; ++it) {  // Newton on the translation
        const Eigen::VectorXd gr = model.gradient(s);
        const Eigen::MatrixXd H(model.hessian(s));
        s.x[0] -= H.topLeftCorner<3, 3>().ldlt().solve(gr.head<3>());
      }
      EXPECT_LE(model.gradient(s).head<3>().norm(), 1e-9 * Fn);
      const double u = (s.x[0] - sys.spheres.x[0]).dot(downhill);
      EXPECT_NEAR(u, mass * g * std::sin(alpha) / kt, 1e-9 * xc);
      EXPECT_NEAR((s.x[0] - sys.spheres.x[0]).dot(m_n), 0, 1e-9 * xc);
      const Eigen::VectorXd lagged = model.lagged_normal_forces();
      model.lag_normal_forces(s);
      EXPECT_LE((model.lagged_normal_forces() - lagged).cwiseAbs().maxCoeff(), 1e-9 * Fn);
      model.commit_increment(s);
      EXPECT_NEAR(wall.contact(0, 0)->xi.dot(downhill), u, 1e-9 * xc);
      EXPECT_LT(kt * wall.contact(0, 0)->xi.norm(), mu * Fn);
    } else {
      for (double u : {1.5 * xc, 10 * xc, 1e3 * xc}) {
        Spheres t = s;
        t.x[0] += u * downhill;
        const double slope = model.gradient(t).head<3>().dot(downhill);
        EXPECT_NEAR(slope, -mass * g * (std::sin(alpha) - mu * std::cos(alpha)), 1e-9 * Fn);
      }
    }
  }
}

}  // namespace
}  // namespace tangle::test
