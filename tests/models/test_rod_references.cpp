// A clamped bonded rod under a dead tip load against references computed here from the section:
// - bent far out of the linear range by a transverse load, against the elastica: the equilibrium
//   of the bonded rod (Newton on its energy minus the load's work, the load raised in steps) and
//   the planar extensible, shear-deformable (Reissner) beam of the same section solved by
//   shooting. The tip converges to the elastica's at second order in the spacing (beyond a coarse
//   range where a higher order still shows), so no modelling error is left;
// - compressed along its axis, against Euler's clamped-free column: the load at which the
//   straight equilibrium stops being stable (the Hessian at it loses positive definiteness) is
//   pi^2 EI / (4 L^2), lowered slightly by the shear and the shortening the bonds allow.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <memory>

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

/// A straight bonded rod of length L along x (spheres at spacing L / bonds, section axis e1 = z,
/// circular wire of diameter kD), its first sphere clamped.
struct BondedRod {
  System sys;
  std::unique_ptr<Model> model;
  std::unique_ptr<DofMask> mask;
  int tip = 0;  ///< first dof of the tip sphere

  BondedRod(double L, int bonds) {
    const Rigidities k = circle(kD);
    BeamStiffness st;
    st.EA = k.EA;
    st.GA = k.GA;
    st.EI1 = st.EI2 = k.EI;
    st.GJ = kE / (2 * (1 + kNu)) * kPi * std::pow(kD, 4) / 32;
    add_chain(sys, "rod", straight(Vec3::Zero(), Vec3::UnitX(), bonds + 1, L / bonds), 0.5 * kD, st);
    ModelSpec bonds_only;
    bonds_only.self_contact = false;
    model = std::make_unique<Model>(sys, bonds_only);
    mask = std::make_unique<DofMask>(sys.spheres.size());
    mask->fix_sphere(0);
    tip = 6 * bonds;
  }

  /// Newton to the equilibrium under the dead tip force `load` [N] (energy E(x) - load . x_tip);
  /// returns the largest residual left.
  double equilibrate(const Vec3& load, double tolerance) {
    double residual = HUGE_VAL;
    for (int it = 0; it < 30; ++it) {
      Eigen::VectorXd g = model->gradient(sys.spheres);
      g.segment<3>(tip) -= load;
      const Eigen::VectorXd gr = mask->restrict(g);
      residual = gr.cwiseAbs().maxCoeff();
      if (residual < tolerance) break;
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(mask->restrict(model->hessian(sys.spheres)));
      EXPECT_EQ(ldlt.info(), Eigen::Success);
      apply_increment(sys.spheres, mask->expand(-ldlt.solve(gr)));
    }
    return residual;
  }
};

/// Tip position of the bonded rod under the dead tip force P along y, the load raised in ten steps.
Eigen::Vector2d bonded_rod_tip(double L, double P, int bonds) {
  BondedRod rod(L, bonds);
  for (int load_step = 1; load_step < 10; ++load_step) rod.equilibrate(Vec3(0, P * load_step / 10, 0), 1e-11 * P);
  EXPECT_LT(rod.equilibrate(Vec3(0, P, 0), 1e-11 * P), 1e-10 * P) << "Newton did not converge";
  return rod.sys.spheres.x.back().head<2>();
}

/// Whether the straight equilibrium of the rod under the axial compression P is stable: the
/// restricted Hessian there is positive definite (no negative pivot of its LDL^T factors).
bool straight_column_stable(double L, double P, int bonds) {
  BondedRod rod(L, bonds);
  EXPECT_LT(rod.equilibrate(Vec3(-P, 0, 0), 1e-12 * P), 1e-10 * P) << "the straight equilibrium";
  EXPECT_LT(rod.sys.spheres.x.back().tail<2>().norm(), 1e-12 * L) << "the column left its axis";
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(rod.mask->restrict(rod.model->hessian(rod.sys.spheres)));
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  return ldlt.vectorD().minCoeff() > 0;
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

// The clamped-free column of L = 20 d: its buckling load, found by bisection on the stability of
// the straight equilibrium, is Euler's pi^2 EI / (4 L^2) with EI of the wire's circle, within the
// shear and shortening corrections of the bonds (of order EI / (GA L^2) and P / EA, each below
// 1e-3 here).
TEST(EulerColumn, ClampedFreeBondedColumnBucklesAtEulersLoad) {
  const double L = 20 * kD, EI = circle(kD).EI, euler = kPi * kPi * EI / (4 * L * L);
  const int bonds = 80;
  ASSERT_TRUE(straight_column_stable(L, 0.9 * euler, bonds));
  ASSERT_FALSE(straight_column_stable(L, 1.1 * euler, bonds));
  double stable = 0.9 * euler, unstable = 1.1 * euler;
  while (unstable - stable > 1e-5 * euler) {
    const double mid = 0.5 * (stable + unstable);
    (straight_column_stable(L, mid, bonds) ? stable : unstable) = mid;
  }
  const double critical = 0.5 * (stable + unstable);
  std::printf("clamped-free column: buckling load %.6g N, Euler %.6g N (ratio %.6f)\n", critical, euler,
              critical / euler);
  EXPECT_NEAR(critical / euler, 1.0, 3e-3);
}

}  // namespace
}  // namespace tangle::test
