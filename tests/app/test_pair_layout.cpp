#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "protocols/pair_layout.hpp"
#include "src/analysis/entanglement.hpp"
#include "protocols/scene.hpp"
#include "tests/core/scene_fixtures.hpp"

namespace tangle {
namespace {

double sampled_distance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  double best = 1e300;
  const int n = 600;
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b)
      best = std::min(best, (p0 + (p1 - p0) * (double(a) / n) - q0 - (q1 - q0) * (double(b) / n)).norm());
  return best;
}

TEST(PairLayout, SegmentDistanceAgreesWithSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 30; ++k) {
    const Vec3 p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng)), q0(u(rng), u(rng), u(rng)),
        q1(u(rng), u(rng), u(rng));
    EXPECT_NEAR(segment_distance(p0, p1, q0, q1), sampled_distance(p0, p1, q0, q1), 5e-3);
    EXPECT_LE(segment_distance(p0, p1, q0, q1), sampled_distance(p0, p1, q0, q1) + 1e-12);
  }
  // Parallel segments.
  EXPECT_NEAR(segment_distance(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(2, 1, 0)), 1.0, 1e-14);
}

// The latched legs sit exactly d + g apart, and moving B further right makes them overlap.
TEST(PairLayout, FullyLatchedLegsAreOneGapApart) {
  for (double theta : {20.0, 40.0, 60.0, 90.0, 120.0}) {
    const ShapeSpec shape = test::paper_staple(theta);
    const PairLayout layout = fully_latched_layout(shape, 0.01);
    const double d = shape.sphere_diameter, g = 0.01 * d;
    EXPECT_NEAR(layout.leg_distance, d + g, 1e-12) << theta;
    const Vec3 &A = layout.centre[0], &B = layout.centre[1], &C = layout.centre[2];
    EXPECT_EQ(A, Vec3::Zero());
    EXPECT_NEAR(B.y(), d + g, 1e-15);
    EXPECT_NEAR(B.z(), -(d + g), 1e-15);
    EXPECT_EQ(layout.rotation_deg[1], Vec3(-90, 0, 0));
    EXPECT_NEAR(C.x() - B.x(), B.x() - A.x(), 1e-15);
    EXPECT_EQ(C.y(), 0.0);
    EXPECT_EQ(C.z(), 0.0);
    EXPECT_EQ(layout.rotation_deg[2], Vec3::Zero());
    // B's crown overlaps A's in x: the staples interlock rather than sit end to end.
    EXPECT_LT(B.x(), shape.values.number("crown")) << theta;
    EXPECT_GT(B.x(), 0.5 * shape.values.number("crown") - 1e-12) << theta;
  }
}

// At 90 deg the legs are perpendicular lines crossing in projection: their distance is
// l - x_B, so the latched offset is x_B = l - (d + g) in closed form.
TEST(PairLayout, RightAngleStapleClosedForm) {
  const ShapeSpec shape = test::paper_staple(90);
  const double d = shape.sphere_diameter;
  EXPECT_NEAR(fully_latched_layout(shape, 0.01).centre[1].x(), shape.values.number("crown") - 1.01 * d, 1e-12);
}

TEST(PairLayout, NearlyClosedStapleIsRefusedNamingTheAngle) {
  try {
    fully_latched_layout(test::paper_staple(5), 0.01);
    FAIL() << "a staple closed to 5 deg was latched";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too closed"), std::string::npos) << e.what();
  }
}

TEST(PairLayout, ShallowStapleCannotLatch) {
  ShapeSpec shape = test::paper_staple(90);
  shape.values.set("legs", 0.4e-3);
  EXPECT_THROW(fully_latched_layout(shape, 0.01), InputError);
}

// The clearance between neighbours is the facing legs' distance d + g for the staple, and
// drops below it as soon as B is pushed on by a tenth of a diameter.
TEST(PairLayout, NeighbourClearanceIsTheLegGapAndSeesAnOverlap) {
  const ShapeSpec shape = test::paper_staple(90);
  PairLayout layout = fully_latched_layout(shape, 0.01);
  const double d = shape.sphere_diameter;
  EXPECT_NEAR(neighbour_clearance(shape, layout), 1.01 * d, 1e-12);
  layout.centre[1].x() += 0.1 * d;
  EXPECT_NEAR(neighbour_clearance(shape, layout), 0.91 * d, 1e-12);
}

// Z staples with legs a quarter turn apart latch without turning: each right leg's plane is
// already perpendicular to the next one's left leg. C is A's image under B's half-turn, so B's
// crown sits midway between A's and C's, and the facing legs are d + g apart on both sides.
TEST(PairLayout, QuarterTwistedZStaplesLatchInOneOrientation) {
  ShapeSpec shape = test::paper_staple(90);
  shape.kind = "z_staple";
  shape.values.set("twist", 90.0);
  const PairLayout layout = fully_latched_layout(shape, 0.01);
  const double d = shape.sphere_diameter;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(layout.rotation_deg[k].norm(), 0, 1e-12) << k;
  EXPECT_NEAR(layout.centre[1].y(), std::sqrt(2.0) * 1.01 * d, 1e-15);
  EXPECT_NEAR(layout.centre[1].z(), 0, 1e-15);
  EXPECT_NEAR((layout.centre[0] + layout.centre[2] - 2 * layout.centre[1]).norm(), 0, 1e-15);
  EXPECT_NEAR(layout.leg_distance, 1.01 * d, 1e-12);
  EXPECT_NEAR(neighbour_clearance(shape, layout), 1.01 * d, 1e-12);
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

std::string pair_scene(double theta, const std::string& kind_lines = "kind = \"staple\"") {
  return "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
         "[shapes.staple]\n" + kind_lines + "\ntheta = " + std::to_string(theta) +
         "\n[pair_test]\nshape = \"staple\"\n";
}

std::string z_staple_lines(double twist) { return "kind = \"z_staple\"\ntwist = " + std::to_string(twist); }

// The discrete spheres of the latched staples keep at least the gap g between particles
// (no initial overlap), and the latched staples are close: within d/10 of touching.
TEST(PairLayout, BuiltStaplesStartApartButLatched) {
  std::vector<std::pair<double, std::string>> cases;
  for (double theta : {20.0, 40.0, 60.0, 90.0, 120.0}) cases.push_back({theta, "kind = \"staple\""});
  for (double twist : {45.0, 90.0, 135.0, 180.0}) cases.push_back({60.0, z_staple_lines(twist)});
  for (const auto& [theta, kind] : cases) {
    const SceneSpec scene = load_scene_text(pair_scene(theta, kind), "<pair>");
    ASSERT_EQ(scene.particles.size(), 3u);
    const BuiltScene built = build_scene(scene);
    const Spheres& s = built.system.spheres;
    const double d = 0.45e-3, g = 0.01 * d;
    double closest = 1e9;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j)
        if (s.particle[i] != s.particle[j]) closest = std::min(closest, (s.x[j] - s.x[i]).norm() - d);
    EXPECT_GE(closest, g * (1 - 1e-6)) << "theta " << theta << ", " << kind;
    EXPECT_LE(closest, 0.1 * d) << "theta " << theta << ", " << kind;
    EXPECT_FALSE(built.groups.at("clamp_A").empty());
    EXPECT_EQ(built.groups.at("clamp_A").size(), built.groups.at("clamp_C").size());
  }
}

// The pair protocol's release criterion on constructed pairs: in the latched layout B is latched
// to A and to C (a backbone crosses the other's nets) and A is not latched to C; B lifted clear
// of the others by three crown lengths is latched to neither.
TEST(PairLayout, ReleaseCriterionTellsLatchedFromUnlatched) {
  std::vector<std::pair<double, std::string>> cases;
  for (double theta : {20.0, 60.0, 90.0, 120.0}) cases.push_back({theta, "kind = \"staple\""});
  cases.push_back({60.0, z_staple_lines(90)});
  for (const auto& [theta, kind] : cases) {
    SCOPED_TRACE("theta " + std::to_string(theta) + ", " + kind);
    const SceneSpec scene = load_scene_text(pair_scene(theta, kind), "<pair>");
    BuiltScene built = build_scene(scene);
    System& sys = built.system;
    EXPECT_TRUE(analysis::latched(sys, 0, 1));
    EXPECT_TRUE(analysis::latched(sys, 1, 2));
    EXPECT_FALSE(analysis::latched(sys, 0, 2));
    const Particle& b = sys.particles[1];
    for (int i = b.first_sphere; i < b.first_sphere + b.sphere_count; ++i) sys.spheres.x[i].z() += 3 * 12.27e-3;
    EXPECT_FALSE(analysis::latched(sys, 0, 1));
    EXPECT_FALSE(analysis::latched(sys, 1, 2));
  }
}

}  // namespace
}  // namespace tangle
