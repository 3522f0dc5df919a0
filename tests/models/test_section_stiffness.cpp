// The material-to-stiffness mapping of docs/design.md §3.1 against closed forms written here:
// the bond coefficients a scene builds, the clamped rod's bending, axial and torsional
// compliance, and the yield moment of the plastic hinge. Nothing below is computed with the
// code's section or stiffness helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "models/model.hpp"
#include "models/rotation.hpp"
#include "protocols/scene.hpp"
#include "src/build/builder.hpp"
#include "validation/analytic_benchmarks.hpp"

namespace tangle::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A material and a wire section, with their rigidities from the closed forms.
struct Wire {
  double E = 0, nu = 0;
  bool circle = false;
  double b = 0, h = 0;  ///< rectangle: b along e1, h along e2 [m]
  double D = 0;         ///< circle [m]

  double G() const { return E / (2 * (1 + nu)); }
  double A() const { return circle ? kPi * D * D / 4 : b * h; }
  double I1() const { return circle ? kPi * std::pow(D, 4) / 64 : b * h * h * h / 12; }
  double I2() const { return circle ? kPi * std::pow(D, 4) / 64 : h * b * b * b / 12; }
  /// Saint-Venant's closed form of docs/design.md §3.1 for the rectangle, a >= c its sides.
  double J() const {
    if (circle) return kPi * std::pow(D, 4) / 32;
    const double a = std::max(b, h), c = std::min(b, h), r = c / a;
    return a * c * c * c * (1.0 / 3.0 - 0.21 * r * (1 - std::pow(r, 4) / 12));
  }
  /// Plastic section modulus about e1.
  double Z() const { return circle ? D * D * D / 6 : b * h * h / 4; }
};

/// Torsion constant of a solid rectangle from the series of the Saint-Venant solution:
/// J = a c^3 / 3 [1 - (192 / pi^5) (c / a) sum_{n odd} tanh(n pi a / (2 c)) / n^5], a >= c.
double rectangle_torsion_series(double b, double h) {
  const double a = std::max(b, h), c = std::min(b, h);
  double sum = 0;
  for (int n = 1; n < 200; n += 2) sum += std::tanh(n * kPi * a / (2 * c)) / std::pow(n, 5);
  return a * c * c * c / 3 * (1 - 192 / std::pow(kPi, 5) * (c / a) * sum);
}

/// Scene text: one material, one shape `wire` of the given kind (its own keys in `shape_keys`),
/// one particle of it, and a short protocol-free run.
std::string wire_scene(const Wire& w, const std::string& shape_keys, double spacing, double yield_stress = 0) {
  std::ostringstream t;
  t.precision(17);
  t << "[materials.metal]\nyoung_modulus = " << w.E << "\npoisson_ratio = " << w.nu << "\ndensity = 7850.0\n"
    << "[shapes.wire]\n" << shape_keys << "\nsphere_diameter = 0.45e-3\nspacing = " << spacing << "\n";
  if (w.circle)
    t << "section = \"circle\"\nwire_diameter = " << w.D << "\n";
  else
    t << "wire_width = " << w.b << "\nwire_thickness = " << w.h << "\n";
  if (yield_stress > 0) t << "yield_stress = " << yield_stress << "\n";
  t << "[[particles]]\nname = \"W\"\nshape = \"wire\"\nrotation = [17.0, -31.0, 11.0]\n"
    << "[solver]\nduration = 1e-3\n";
  return t.str();
}

BuiltScene build_wire(const Wire& w, const std::string& shape_keys, double spacing, double yield_stress = 0) {
  return build_scene(load_scene_text(wire_scene(w, shape_keys, spacing, yield_stress), "<wire>"));
}

// A rectangle with unequal sides, so that swapping the two bending axes is seen, in a material
// other than the defaults.
const Wire kRectangle{150e9, 0.27, false, 0.52e-3, 0.38e-3, 0};
const Wire kCircle{190e9, 0.31, true, 0, 0, 0.41e-3};

TEST(SectionClosedForms, SaintVenantFormIsWithinItsAccuracyOfTheSeries) {
  // The closed form of the design is Roark's fit of the series, good to about 0.5 % for any
  // aspect ratio; for a square the series gives 0.1406 a^4.
  EXPECT_NEAR(rectangle_torsion_series(1, 1), 0.1406, 1e-4);
  for (double ratio : {1.0, 0.9, 0.73, 0.5, 0.2}) {
    const Wire w{1, 0, false, 1, ratio, 0};
    EXPECT_NEAR(w.J() / rectangle_torsion_series(1, ratio), 1.0, 6e-3) << ratio;
  }
}

/// Every bond's five stiffnesses against E A / s, G A / s, E I1 / s, E I2 / s and G J / s with
/// s its rest length, which the discretisation keeps at most the spacing.
void expect_closed_form_bonds(const System& system, const Wire& w, double spacing) {
  ASSERT_GT(system.bonds.size(), 3u);
  for (const Bond& b : system.bonds) {
    SCOPED_TRACE(b.i);
    const double s = b.r0;
    EXPECT_EQ((system.spheres.x[b.j] - system.spheres.x[b.i]).norm(), s);
    EXPECT_LE(s, spacing * (1 + 1e-12));
    EXPECT_GT(s, 0.5 * spacing);
    EXPECT_NEAR(b.k_r / (w.E * w.A() / s), 1, 1e-12);
    EXPECT_NEAR(b.k_s / (w.G() * w.A() / s), 1, 1e-12);
    EXPECT_NEAR(b.k_b1 / (w.E * w.I1() / s), 1, 1e-12);
    EXPECT_NEAR(b.k_b2 / (w.E * w.I2() / s), 1, 1e-12);
    EXPECT_NEAR(b.k_t / (w.G() * w.J() / s), 1, 1e-12);
    EXPECT_EQ(b.yield_moment, std::numeric_limits<double>::infinity());
  }
}

TEST(SectionStiffness, StapleBondsOfARectangularWire) {
  const double spacing = 0.41e-3;  // not a divisor of the crown or legs: bonds of three lengths
  const BuiltScene built =
      build_wire(kRectangle, "kind = \"staple\"\ncrown = 12.27e-3\nlegs = 5.78e-3\ntheta = 70.0", spacing);
  expect_closed_form_bonds(built.system, kRectangle, spacing);
  // e1, the width's axis, is the staple's plane normal: bending about it stays in the plane.
  const Particle& p = built.system.particles[0];
  const Vec3 normal = (p.backbone[1] - p.backbone[0]).cross(p.backbone[2] - p.backbone[1]).normalized();
  for (const Bond& b : built.system.bonds)
    EXPECT_NEAR(std::abs((built.system.spheres.q[b.i] * b.e1).dot(normal)), 1.0, 1e-12) << b.i;
}

TEST(SectionStiffness, RodBondsOfACircularWire) {
  const BuiltScene built = build_wire(kCircle, "kind = \"rod\"\nlength = 6e-3", 0.3e-3);
  expect_closed_form_bonds(built.system, kCircle, 0.3e-3);
}

/// A rod of 20 sphere diameters at half-diameter spacing, built from the scene.
struct ClampedRod {
  BuiltScene built;
  double length = 6 * 1.5e-3, spacing = 0;
  Vec3 t, e1, e2;  ///< world axis of the rod and of its section
  explicit ClampedRod(const Wire& w) : built(build_wire(w, "kind = \"rod\"\nlength = 9e-3", 0.225e-3)) {
    const System& s = built.system;
    spacing = length / static_cast<double>(s.bonds.size());
    const Bond& b = s.bonds[0];
    const Quat q = s.spheres.q[b.i];
    t = q * b.t;
    e1 = q * b.e1;
    e2 = q * b.e2;
  }
  /// The tip's generalised displacement under a tip force F and moment M.
  Vec6 tip(const Vec3& F, const Vec3& M) const {
    Vec6 load;
    load << F, M;
    return validation::clamped_tip_response(built.system, load);
  }
};

/// Tip deflection of the bonded rod under a tip force P (docs/design.md §3.1): Timoshenko with
/// shear factor 1 less the trapezoidal rule's deficit of the discrete curvature.
double bonded_rod_deflection(double P, double L, double s, double EI, double GA) {
  return P * L * L * L / (3 * EI) + P * L / GA - P * L * s * s / (12 * EI);
}

TEST(SectionStiffness, ClampedRectangularRodBendsAboutBothAxesAsTheClosedForms) {
  const ClampedRod rod(kRectangle);
  const Wire& w = kRectangle;
  const double L = rod.length, s = rod.spacing, P = 1e-3;
  ASSERT_NEAR(s, 0.225e-3, 1e-15);
  // A force along e2 bends about e1 (I1 = b h^3 / 12); along e1 about e2 (I2 = h b^3 / 12).
  const double along_e2 = rod.tip(P * rod.e2, Vec3::Zero()).head<3>().dot(rod.e2);
  const double along_e1 = rod.tip(P * rod.e1, Vec3::Zero()).head<3>().dot(rod.e1);
  EXPECT_NEAR(along_e2 / bonded_rod_deflection(P, L, s, w.E * w.I1(), w.G() * w.A()), 1, 1e-7);
  EXPECT_NEAR(along_e1 / bonded_rod_deflection(P, L, s, w.E * w.I2(), w.G() * w.A()), 1, 1e-7);
  // The shear part P L / (G A) is 1e-3 of the deflection here, far above the tolerance: a wrong
  // G is seen.
  EXPECT_GT(P * L / (w.G() * w.A()) / along_e2, 5e-4);
}

TEST(SectionStiffness, ClampedRodsStretchAndTwistAsTheClosedForms) {
  for (const Wire& w : {kRectangle, kCircle}) {
    SCOPED_TRACE(w.circle ? "circle" : "rectangle");
    const ClampedRod rod(w);
    const double L = rod.length, F = 1.0, T = 1e-4;
    EXPECT_NEAR(rod.tip(F * rod.t, Vec3::Zero()).head<3>().dot(rod.t) / (F * L / (w.E * w.A())), 1, 1e-9);
    EXPECT_NEAR(rod.tip(Vec3::Zero(), T * rod.t).tail<3>().dot(rod.t) / (T * L / (w.G() * w.J())), 1, 1e-9);
  }
}

// With a yield stress the in-plane bending moment of every bond saturates at M_y = sigma_y Z,
// Z = b h^2 / 4 the plastic modulus of the rectangle. The bond is bent by turning its spheres by
// -phi/2 and +phi/2 about e1, which leaves the chord on the mean sphere axis: the shear term
// then only keeps its second-order residue, a moment below G A s phi^3 / 16.
TEST(SectionStiffness, PlasticHingeYieldsAtSigmaYTimesThePlasticModulus) {
  const Wire& w = kRectangle;
  const double sigma_y = 1.2e9, My = sigma_y * w.Z(), s = 0.4e-3;
  BuiltScene built = build_wire(w, "kind = \"rod\"\nlength = 0.4e-3", s, sigma_y);
  System& sys = built.system;
  ASSERT_EQ(sys.bonds.size(), 1u);
  const Bond& b = sys.bonds[0];
  EXPECT_NEAR(b.yield_moment / My, 1, 1e-12);
  ModelSpec bonds_only;
  bonds_only.self_contact = false;
  Model model(sys, bonds_only);
  const Quat q0 = sys.spheres.q[0];
  const Vec3 e1 = q0 * b.e1;
  const double phi_y = My / (w.E * w.I1() / s);
  std::vector<Vec3> f, t;
  double moment = 0;
  for (int k = 1; k <= 40; ++k) {
    const double phi = 2 * phi_y * k / 40;
    sys.spheres.q[0] = (exp_map(-0.5 * phi * e1) * q0).normalized();
    sys.spheres.q[1] = (exp_map(0.5 * phi * e1) * q0).normalized();
    model.accumulate_forces(sys.spheres, 1e-7, f, t);
    moment = 0.5 * (t[0] - t[1]).dot(e1);  // the moment the bond resists the bend with
    const double residue = w.G() * w.A() * s * std::pow(phi, 3) / 16 + 1e-9 * My;
    if (phi < 0.99 * phi_y) {
      EXPECT_NEAR(moment, w.E * w.I1() / s * phi, residue) << phi / phi_y;
    } else if (phi > phi_y) {
      EXPECT_NEAR(moment, My, residue) << phi / phi_y;
    }
  }
  EXPECT_NEAR(moment / My, 1, 3e-3);  // the last bend, twice the yield rotation
}

}  // namespace
}  // namespace tangle::test
