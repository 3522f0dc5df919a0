#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "protocols/pair_layout.hpp"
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
    EXPECT_NEAR(layout.y_B, d + g, 1e-15);
    EXPECT_NEAR(layout.z_B, -(d + g), 1e-15);
    EXPECT_NEAR(layout.x_C - layout.x_B, layout.x_B - layout.x_A, 1e-15);
    // B's crown overlaps A's in x: the staples interlock rather than sit end to end.
    EXPECT_LT(layout.x_B, shape.values.number("crown")) << theta;
    EXPECT_GT(layout.x_B, 0.5 * shape.values.number("crown") - 1e-12) << theta;
  }
}

// At 90 deg the legs are perpendicular lines crossing in projection: their distance is
// l - x_B, so the latched offset is x_B = l - (d + g) in closed form.
TEST(PairLayout, RightAngleStapleClosedForm) {
  const ShapeSpec shape = test::paper_staple(90);
  const double d = shape.sphere_diameter;
  EXPECT_NEAR(fully_latched_layout(shape, 0.01).x_B, shape.values.number("crown") - 1.01 * d, 1e-12);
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

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

std::string pair_scene(double theta) {
  return "[materials.steel]\nyoung_modulus = 200e9\npoisson_ratio = 0.3\ndensity = 7850.0\n"
         "[shapes.staple]\nkind = \"staple\"\ntheta = " + std::to_string(theta) +
         "\n[pair_test]\nshape = \"staple\"\n";
}

// The discrete spheres of the latched staples keep at least the gap g between particles
// (no initial overlap), and the latched staples are close: within d/10 of touching.
TEST(PairLayout, BuiltStaplesStartApartButLatched) {
  for (double theta : {20.0, 40.0, 60.0, 90.0, 120.0}) {
    const SceneSpec scene = load_scene_text(pair_scene(theta), "<pair>");
    ASSERT_EQ(scene.particles.size(), 3u);
    const BuiltScene built = build_scene(scene);
    const Spheres& s = built.system.spheres;
    const double d = 0.45e-3, g = 0.01 * d;
    double closest = 1e9;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t j = i + 1; j < s.size(); ++j)
        if (s.particle[i] != s.particle[j]) closest = std::min(closest, (s.x[j] - s.x[i]).norm() - d);
    EXPECT_GE(closest, g * (1 - 1e-6)) << "theta " << theta;
    EXPECT_LE(closest, 0.1 * d) << "theta " << theta;
    EXPECT_FALSE(built.groups.at("clamp_A").empty());
    EXPECT_EQ(built.groups.at("clamp_A").size(), built.groups.at("clamp_C").size());
  }
}

}  // namespace
}  // namespace tangle
