// A clamped rod bent far out of the linear range by a dead tip load, against the elastica: the
// equilibrium of the bonded rod (Newton on its energy minus the load's work, the load raised in
// steps) and the planar extensible, shear-deformable (Reissner) beam of the same section solved
// by shooting here. The rod's tip converges to the elastica's at second order in the spacing
// (beyond a coarse range where a higher order still shows), so no modelling error is left.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <cmath>

#include "fixtures.hpp"
#include "models/dofs.hpp"
#include "models/model.hpp"

namespace tangle::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kD = 0.45e-3, kE = 200e9, kNu = 0.3;

struct Rigidities {
  double EA, GA, EI;
};
Rigidities circle(double D) {
  const double A = kPi * D * D / 4;
  return {kE * A, kE / (2 * (1 + kNu)) * A, kE * kPi * std::pow(D, 4) / 64};
}

/// Tip position (along the rod, across it) of the Reissner cantilever of length L clamped along
/// x, under a dead tip force P along y: the end force n = (0, P) is constant; shooting on the
/// clamp moment m0 until the free end carries no moment.
Eigen::Vector2d elastica_tip(double L, double P, const Rigidities& k) {
  const int steps = 2000;
  auto shoot = [&](double m0, Eigen::Vector2d* tip) {
    Eigen::Vector4d y(0, 0, 0, m0);  // x, y, section angle, moment
    const auto rate = [&](const Eigen::Vector4d& z) {
      const double c = std::cos(z[2]), s = std::sin(z[2]);
      const double stretch = 1 + P * s / k.EA, shear = P * c / k.GA;  // N = n.t, Q = n.t_perp
      const double dx = stretch * c - shear * s, dy = stretch * s + shear * c;
      return Eigen::Vector4d(dx, dy, z[3] / k.EI, -dx * P);  // m' = -(r' x n)
    };
    const double ds = L / steps;
    for (int i = 0; i < steps; ++i) {
      const Eigen::Vector4d a = rate(y), b = rate(y + 0.5 * ds * a), c = rate(y + 0.5 * ds * b), d = rate(y + ds * c);
      y += ds / 6 * (a + 2 * b + 2 * c + d);
    }
    if (tip) *tip = y.head<2>();
    return y[3];
  };
  double m0 = P * L, step = 1e-6 * P * L;  // the linear clamp moment to start
  for (int it = 0; it < 50; ++it) {
    const double r = shoot(m0, nullptr);
    if (std::abs(r) < 1e-13 * P * L) break;
    m0 -= r * 2 * step / (shoot(m0 + step, nullptr) - shoot(m0 - step, nullptr));
  }
  Eigen::Vector2d tip;
  EXPECT_LT(std::abs(shoot(m0, &tip)), 1e-11 * P * L) << "shooting did not converge";
  return tip;
}

/// Tip position of the bonded rod (spheres along x at spacing L / bonds, section axis e1 = z, the
/// first sphere clamped) under the dead tip force P along y: Newton on E(x) - P y_tip with the
/// model's Hessian, the load raised in ten steps.
Eigen::Vector2d bonded_rod_tip(double L, double P, int bonds) {
  System sys;
  const double s = L / bonds;
  const Rigidities k = circle(kD);
  BeamStiffness st;
  st.EA = k.EA;
  st.GA = k.GA;
  st.EI1 = st.EI2 = k.EI;
  st.GJ = kE / (2 * (1 + kNu)) * kPi * std::pow(kD, 4) / 32;
  add_chain(sys, "rod", straight(Vec3::Zero(), Vec3::UnitX(), bonds + 1, s), 0.5 * kD, st);
  ModelSpec bonds_only;
  bonds_only.self_contact = false;
  const Model model(sys, bonds_only);
  DofMask mask(sys.spheres.size());
  mask.fix_sphere(0);
  const int tip_y = 6 * bonds + 1;
  for (int load_step = 1; load_step <= 10; ++load_step) {
    const double load = P * load_step / 10;
    for (int it = 0; it < 30; ++it) {
      Eigen::VectorXd g = model.gradient(sys.spheres);
      g[tip_y] -= load;
      const Eigen::VectorXd gr = mask.restrict(g);
      if (gr.cwiseAbs().maxCoeff() < 1e-11 * P) break;
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(mask.restrict(model.hessian(sys.spheres)));
      EXPECT_EQ(ldlt.info(), Eigen::Success);
      apply_increment(sys.spheres, mask.expand(-ldlt.solve(gr)));
    }
  }
  Eigen::VectorXd g = model.gradient(sys.spheres);
  g[tip_y] -= P;
  EXPECT_LT(mask.restrict(g).cwiseAbs().maxCoeff(), 1e-10 * P) << "Newton did not converge";
  return sys.spheres.x.back().head<2>();
}

// P L^2 / EI = 3: the tip turns by about 1 rad and comes back by about a quarter of the length
// (linear theory would put it at L across, unmoved along). Both coordinates of the tip are
// compared, each on the scale of L.
TEST(ElasticaCantilever, LargeDeflectionUnderADeadTipLoad) {
  const double L = 20 * kD, EI = circle(kD).EI, P = 3 * EI / (L * L);
  const Eigen::Vector2d exact = elastica_tip(L, P, circle(kD));
  ASSERT_LT(exact.x(), 0.85 * L) << "the premise: far from the linear range";
  ASSERT_GT(exact.y(), 0.5 * L);
  double error[3];
  const int bonds[3] = {40, 80, 160};  // s = d/2, d/4, d/8
  for (int k = 0; k < 3; ++k) error[k] = (bonded_rod_tip(L, P, bonds[k]) - exact).norm() / L;
  std::printf("elastica tip (%.9g, %.9g) L; bonded rod tip errors %.2e, %.2e, %.2e L at s = d/2, d/4, d/8\n",
              exact.x() / L, exact.y() / L, error[0], error[1], error[2]);
  EXPECT_GT(error[0], error[1]);
  EXPECT_NEAR(error[1] / error[2], 4.0, 0.6) << "second order in the spacing";
  EXPECT_LT(error[2], 1e-5);
}

}  // namespace
}  // namespace tangle::test
