#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "src/analysis/entanglement.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "tests/core/scene_fixtures.hpp"

namespace tangle::analysis {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double l = 12.27e-3, w = 5.78e-3, d = 0.45e-3;  // the paper staple: crown, legs, sphere

struct Placement {
  Vec3 position;
  Mat3 rotation = Mat3::Identity();
};

Mat3 about_x(double deg) { return Eigen::AngleAxisd(deg * kPi / 180, Vec3::UnitX()).toRotationMatrix(); }

// Theta = 90 staples built by the scene builder. In its own frame a staple lies in the plane
// y = 0 with its crown from (-l/2, 0, 0) to (l/2, 0, 0) and its legs down to z = -w.
System build_staples(const std::vector<Placement>& placements) {
  SceneSpec scene = test::scene_with_shape(test::paper_staple(90));
  for (const Placement& placement : placements) {
    PlacementSpec p;
    p.name = "s" + std::to_string(scene.particles.size());
    p.shape = "staple";
    p.position = placement.position;
    const Eigen::AngleAxisd aa(placement.rotation);
    p.rotation_deg = aa.axis() * aa.angle() * 180 / kPi;
    scene.particles.push_back(p);
  }
  return build_scene(scene).system;
}

// A staple in the plane z = z0, its legs along +y from y = -w/2 to w/2 and its left leg at
// x = x_left: a staple at the origin has that leg through its net (when |x_left| < l/2 and
// -w < z0 < 0) and its own right leg through the new staple's net when x_left < l/2 < x_left + l.
Placement hooked(double x_left, double z0) { return {Vec3(x_left + l / 2, -w / 2, z0), about_x(90)}; }

EntanglementResult entangle(const System& system, double pinball = 2 * l) {
  return entanglement(system, staple_vertices(system), pinball);
}

TEST(StapleVertices, AreTheSpheresOnTheBackboneVertices) {
  const System system = build_staples({{Vec3(1e-3, 2e-3, 3e-3), about_x(30)}});
  const Particle& p = system.particles[0];
  const StapleVertices v = staple_vertices(system, 0);
  // 13 intervals along each leg and 28 along the crown at spacing d: 55 spheres.
  ASSERT_EQ(p.sphere_count, 55);
  EXPECT_EQ(v.tip_left, 0);
  EXPECT_EQ(v.elbow_left, 13);
  EXPECT_EQ(v.elbow_right, 41);
  EXPECT_EQ(v.tip_right, 54);
  EXPECT_NEAR((system.spheres.x[v.elbow_right] - system.spheres.x[v.elbow_left]).norm(), l, 1e-12);
  EXPECT_NEAR((system.spheres.x[v.tip_left] - system.spheres.x[v.elbow_left]).norm(), w, 1e-12);
}

// The vertex spheres are those the builder put on the vertices, whatever the state.
TEST(StapleVertices, FollowADeformedStateAndRefuseANonStaple) {
  System system = build_staples({{Vec3::Zero()}});
  system.spheres.x[13].z() += 0.1e-3;
  EXPECT_EQ(staple_vertices(system, 0).elbow_left, 13);

  SceneSpec scene = test::scene_with_shape(test::paper_staple(90));
  ShapeSpec rod = test::paper_staple(90);
  rod.name = "rod";
  rod.kind = "rod";
  rod.values = ValueTable();
  rod.values.set("length", 5e-3);
  scene.shapes["rod"] = rod;
  PlacementSpec p;
  p.name = "r";
  p.shape = "rod";
  scene.particles.push_back(p);
  EXPECT_THROW(staple_vertices(build_scene(scene).system), InputError);
}

TEST(SegmentCrosses, CrossingMissingInPlaneAndTouching) {
  const Triangle t(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  auto crosses = [&](Vec3 p, Vec3 q) { return segment_crosses(t, p, q); };
  EXPECT_TRUE(crosses(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.3, 1)));
  EXPECT_TRUE(crosses(Vec3(0.2, 0.3, 1), Vec3(0.2, 0.2, -1)));
  EXPECT_FALSE(crosses(Vec3(0.6, 0.6, -1), Vec3(0.6, 0.6, 1))) << "beyond the hypotenuse";
  EXPECT_FALSE(crosses(Vec3(0.2, 0.2, 0.5), Vec3(0.2, 0.2, 1))) << "ends before the plane";
  EXPECT_FALSE(crosses(Vec3(0.1, 0.1, 0), Vec3(0.5, 0.2, 0))) << "lies in the plane";
  EXPECT_FALSE(crosses(Vec3(-1, 0.2, 0), Vec3(2, 0.2, 0))) << "lies in the plane, across the triangle";
  EXPECT_FALSE(crosses(Vec3(0.1, 0.1, 0.2), Vec3(0.5, 0.2, 0.2))) << "parallel to the plane";
  // Closed triangle: vertices, edges and segment ends on the triangle count.
  EXPECT_TRUE(crosses(Vec3(0, 0, -1), Vec3(0, 0, 1)));
  EXPECT_TRUE(crosses(Vec3(1, 0, -1), Vec3(1, 0, 1)));
  EXPECT_TRUE(crosses(Vec3(0.5, 0, -1), Vec3(0.5, 0, 1)));
  EXPECT_TRUE(crosses(Vec3(0.2, 0.2, 0), Vec3(0.2, 0.2, 1)));
  EXPECT_FALSE(crosses(Vec3(-1e-9, -1e-9, -1), Vec3(-1e-9, -1e-9, 1))) << "just outside a vertex";
  EXPECT_FALSE(crosses(Vec3(0.2, 0.2, 0.3), Vec3(0.2, 0.2, 0.3))) << "a segment of zero length";
}

TEST(SegmentCrosses, ATriangleOfZeroAreaHasNoNet) {
  const Triangle flat(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0));
  EXPECT_EQ(flat.normal, Vec3::Zero());
  EXPECT_FALSE(segment_crosses(flat, Vec3(0.5, 0, -1), Vec3(0.5, 0, 1)));
  EXPECT_FALSE(segment_crosses(flat, Vec3(0.5, -1, 0), Vec3(0.5, 1, 0)));
}

// Segments through random points of the diagonal E_L-T_R of a non-planar quadrilateral, from
// one side of both nets to the other, cross at least one net: there is no gap between them.
// (A segment that passes from one side of the fold to the same side only grazes it.)
TEST(SegmentCrosses, NetsLeaveNoGapAlongTheirDiagonal) {
  Spheres s;
  s.x = {Vec3(0.1, 0.02, -0.9), Vec3(0, 0, 0), Vec3(1.3, 0.1, 0.05), Vec3(1.1, -0.3, -1.0)};
  const auto nets = staple_nets(s, {0, 1, 2, 3});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1), v(-1, 1);
  int trials = 0;
  while (trials < 2000) {
    const Vec3 dir = Vec3(v(rng), v(rng), v(rng)).normalized();
    if (dir.dot(nets[0].normal) * dir.dot(nets[1].normal) <= 0) continue;
    const Vec3 on_diagonal = s.x[1] + u(rng) * (s.x[3] - s.x[1]);
    const Vec3 p = on_diagonal - dir, q = on_diagonal + dir;
    EXPECT_TRUE(segment_crosses(nets[0], p, q) || segment_crosses(nets[1], p, q)) << "trial " << trials;
    ++trials;
  }
}

TEST(Entanglement, TwoInterlockedStaplesAreEntangled) {
  const System system = build_staples({{Vec3::Zero()}, hooked(l / 2 - 2e-3, -w / 2)});
  const auto v = staple_vertices(system);
  EXPECT_TRUE(pierces(system, 1, v[0]));
  EXPECT_TRUE(pierces(system, 0, v[1]));
  const EntanglementResult r = entangle(system);
  EXPECT_EQ(r.count, (std::vector<int>{1, 1}));
  EXPECT_EQ(r.pairs, (std::vector<std::pair<int, int>>{{0, 1}}));
  EXPECT_EQ(r.particle, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(r.mean, 1.0);
}

// A - B - C: B hooks A with its left leg and C with its right; A and C are coplanar.
TEST(Entanglement, AChainOfThreeCountsTheMiddleTwice) {
  const double x_left = l / 2 - 2e-3, x_right = x_left + l;
  const System system =
      build_staples({{Vec3::Zero()}, hooked(x_left, -w / 2), {Vec3(x_right - 2e-3 + l / 2, 0, 0)}});
  const EntanglementResult r = entangle(system);
  EXPECT_EQ(r.count, (std::vector<int>{1, 2, 1}));
  EXPECT_EQ(r.pairs, (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
  EXPECT_DOUBLE_EQ(r.mean, 4.0 / 3);
  EXPECT_EQ(entanglement_histogram(r.count), (std::vector<int>{0, 2, 1}));
}

TEST(Entanglement, SeparatedStaplesAreNot) {
  const System system = build_staples({{Vec3::Zero()}, hooked(l / 2 - 2e-3 + 50e-3, -w / 2)});
  const EntanglementResult r = entangle(system);
  EXPECT_EQ(r.count, (std::vector<int>{0, 0}));
  EXPECT_TRUE(r.pairs.empty());
  EXPECT_EQ(r.mean, 0.0);
}

TEST(Entanglement, StaplesTouchingCrownToCrownAreNot) {
  // Coplanar, legs opposite (the second one's backbone lies in the first one's plane), and
  // side by side in parallel planes.
  for (const Placement& other : {Placement{Vec3(0, 0, d), about_x(180)}, Placement{Vec3(0, d, 0)}}) {
    const System system = build_staples({{Vec3::Zero()}, other});
    const auto v = staple_vertices(system);
    EXPECT_FALSE(pierces(system, 1, v[0]));
    EXPECT_FALSE(pierces(system, 0, v[1]));
    EXPECT_EQ(entangle(system).count, (std::vector<int>{0, 0}));
  }
}

TEST(Entanglement, OneSidedPiercingIsNotCounted) {
  // The second staple lies in the plane x = 0, legs along +y, its crown going down from
  // z = -w/2: its upper leg crosses the first one's net, which reaches nowhere into its own.
  Mat3 legs_along_y_crown_down;
  legs_along_y_crown_down.col(0) = -Vec3::UnitZ();
  legs_along_y_crown_down.col(1) = Vec3::UnitX();
  legs_along_y_crown_down.col(2) = -Vec3::UnitY();
  const System system = build_staples({{Vec3::Zero()}, {Vec3(0, -w / 2, -w / 2 - l / 2), legs_along_y_crown_down}});
  const auto v = staple_vertices(system);
  EXPECT_TRUE(pierces(system, 1, v[0]));
  EXPECT_FALSE(pierces(system, 0, v[1]));
  const EntanglementResult r = entangle(system);
  EXPECT_EQ(r.count, (std::vector<int>{0, 0}));
  EXPECT_TRUE(r.pairs.empty());
}

TEST(Entanglement, NetsFollowTheDeformedStaple) {
  // The right tip sphere (last sphere) of staple 0 moves 3 mm along the crown, inwards or
  // outwards. A leg 0.5 mm inside its right leg and 0.5 mm above its tip line pierces the
  // undeformed net, not the inward-bent one; a leg 1 mm outside pierces only the outward-bent one.
  struct Case {
    double leg_x, tip_shift;
    bool before, after;
  };
  for (const Case& c : {Case{l / 2 - 0.5e-3, -3e-3, true, false}, Case{l / 2 + 1e-3, 3e-3, false, true}}) {
    System system = build_staples({{Vec3::Zero()}, hooked(c.leg_x, -w + 0.5e-3)});
    const auto v = staple_vertices(system);
    EXPECT_EQ(pierces(system, 1, v[0]), c.before);
    system.spheres.x[v[0].tip_right].x() += c.tip_shift;
    EXPECT_EQ(pierces(system, 1, v[0]), c.after);
  }
}

TEST(Entanglement, OnlyNeighboursInsideThePinballCount) {
  const System system = build_staples({{Vec3::Zero()}, hooked(l / 2 - 2e-3, -w / 2)});
  Vec3 centre[2];
  for (int p = 0; p < 2; ++p) {
    centre[p].setZero();
    for (int s = 0; s < 55; ++s) centre[p] += system.spheres.x[55 * p + s] / 55;
  }
  const double distance = (centre[1] - centre[0]).norm();
  EXPECT_EQ(entangle(system, 0.9 * distance).count, (std::vector<int>{0, 0}));
  EXPECT_EQ(entangle(system, 1.1 * distance).count, (std::vector<int>{1, 1}));
}

TEST(Entanglement, EmptyInputAndBadRadius) {
  const System empty;
  const EntanglementResult r = entanglement(empty, {}, 2 * l);
  EXPECT_TRUE(r.count.empty());
  EXPECT_TRUE(r.pairs.empty());
  EXPECT_EQ(r.mean, 0.0);
  EXPECT_TRUE(entanglement_histogram({}).empty());
  EXPECT_TRUE(staple_vertices(empty).empty());
  EXPECT_THROW(entanglement(empty, {}, 0.0), InputError);
  EXPECT_THROW(entanglement(empty, {}, std::nan("")), InputError);
}

TEST(Entanglement, AStapleGivenTwiceIsRefused) {
  const System system = build_staples({{Vec3::Zero()}});
  const StapleVertices v = staple_vertices(system, 0);
  EXPECT_THROW(entanglement(system, {v, v}, 2 * l), InvariantError);
}

}  // namespace
}  // namespace tangle::analysis
