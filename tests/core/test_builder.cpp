#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "tests/core/scene_fixtures.hpp"

namespace tangle {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double l = 12.27e-3, w = 5.78e-3, d = 0.45e-3;

BuiltScene one_particle(const ShapeSpec& shape) {
  SceneSpec scene = test::scene_with_shape(shape);
  PlacementSpec p;
  p.name = "A";
  p.shape = shape.name;
  scene.particles.push_back(p);
  return build_scene(scene);
}

BuiltScene one_staple(double theta_deg, double spacing = d) { return one_particle(test::paper_staple(theta_deg, spacing)); }

// Legs: ceil(w/s) = 13 intervals each; crown: ceil(l/s) = 28 intervals; plus the first vertex.
TEST(Builder, StapleSphereCountAndPositions) {
  for (double theta : {20.0, 90.0, 120.0}) {
    const BuiltScene b = one_staple(theta);
    const Spheres& s = b.system.spheres;
    ASSERT_EQ(s.size(), 55u) << "theta " << theta;
    EXPECT_EQ(b.system.bonds.size(), 54u);
    const double th = theta * kPi / 180;
    const Vec3 tip_left(-l / 2 + w * std::cos(th), 0, -w * std::sin(th));
    const Vec3 tip_right(l / 2 - w * std::cos(th), 0, -w * std::sin(th));
    EXPECT_LT((s.x[0] - tip_left).norm(), 1e-15);
    EXPECT_LT((s.x[13] - Vec3(-l / 2, 0, 0)).norm(), 1e-15);
    EXPECT_LT((s.x[41] - Vec3(l / 2, 0, 0)).norm(), 1e-15);
    EXPECT_LT((s.x[54] - tip_right).norm(), 1e-15);
    for (const Bond& bond : b.system.bonds) EXPECT_LE(bond.r0, d * (1 + 1e-12));
    EXPECT_NEAR(b.system.bonds[0].r0, w / 13, 1e-15);
    EXPECT_NEAR(b.system.bonds[20].r0, l / 28, 1e-15);
  }
}

TEST(Builder, ElbowAngleRecoveredFromSpheres) {
  for (double theta : {20.0, 90.0, 120.0}) {
    const Spheres& s = one_staple(theta).system.spheres;
    for (int elbow : {13, 41}) {
      const Vec3 a = s.x[elbow - 1] - s.x[elbow], c = s.x[elbow + 1] - s.x[elbow];
      const double angle = std::acos(a.dot(c) / (a.norm() * c.norm())) * 180 / kPi;
      EXPECT_NEAR(angle, theta, 1e-9) << "elbow sphere " << elbow;
    }
  }
}

TEST(Builder, MassIsWireMass) {
  const Spheres& s = one_staple(60).system.spheres;
  double total = 0;
  for (double m : s.mass) total += m;
  const double area = 0.48e-3 * 0.43e-3;
  EXPECT_NEAR(total, 7850 * area * (l + 2 * w), 1e-12 * total);
}

TEST(Builder, BondReferenceIsStressFree) {
  const BuiltScene b = one_staple(40);
  for (const Bond& bond : b.system.bonds) {
    const Spheres& s = b.system.spheres;
    const Vec3 d_world = s.x[bond.j] - s.x[bond.i];
    EXPECT_LT((s.q[bond.i] * bond.b_i - d_world).norm(), 1e-15);
    EXPECT_LT((s.q[bond.j] * bond.b_j + d_world).norm(), 1e-15);
    EXPECT_LT((s.q[bond.i].conjugate() * s.q[bond.j]).angularDistance(bond.Q0), 1e-12);
    EXPECT_NEAR(bond.e1.dot(bond.t), 0, 1e-14);
    EXPECT_NEAR(bond.e2.dot(bond.t), 0, 1e-14);
    EXPECT_NEAR(bond.e1.norm(), 1, 1e-14);
    EXPECT_NEAR(bond.e1.cross(bond.e2).dot(bond.t), 1, 1e-14);
    EXPECT_NEAR(bond.k_r * bond.r0, 200e9 * 0.48e-3 * 0.43e-3, 1.0);
  }
}

// At theta = 90 deg no sphere of a leg reaches the crown (0.62 mm apart at the elbow), so
// the only stress-free overlaps are consecutive spheres.
TEST(Builder, ExclusionsAtNinetyDegreesAreConsecutivePairs) {
  const BuiltScene b = one_staple(90);
  ASSERT_EQ(b.system.exclusions.size(), 54u);
  for (int i = 0; i + 1 < 55; ++i) EXPECT_TRUE(b.system.exclusions.excluded(i, i + 1));
}

TEST(Builder, ExclusionsAtTwentyDegreesAreExactlyTheOverlappingPairs) {
  const BuiltScene b = one_staple(20);
  const Spheres& s = b.system.spheres;
  std::set<std::uint64_t> overlapping;
  for (int i = 0; i < 55; ++i)
    for (int j = i + 1; j < 55; ++j)
      if ((s.x[j] - s.x[i]).norm() <= d * (1 + 1e-9)) overlapping.insert(ContactExclusions::key(i, j));
  const std::set<std::uint64_t> excluded(b.system.exclusions.keys().begin(), b.system.exclusions.keys().end());
  EXPECT_EQ(excluded, overlapping);
  EXPECT_GT(excluded.size(), 54u) << "at 20 deg, leg spheres next to the elbow overlap the crown";
  // A leg tip is far from the crown: self-contact stays possible there.
  EXPECT_TRUE(b.system.may_contact(0, 20));
}

TEST(Builder, FinerSpacingAddsSpheres) {
  const BuiltScene b = one_staple(90, d / 2);
  EXPECT_EQ(b.system.spheres.size(), 1u + 2 * 26 + 55);
}

BuiltScene one_z_staple(double theta_deg, double twist_deg) {
  ShapeSpec shape = test::paper_staple(theta_deg);
  shape.kind = "z_staple";
  shape.values.set("twist", twist_deg);
  return one_particle(shape);
}

TEST(Builder, UntwistedZStapleIsTheStaple) {
  const BuiltScene z = one_z_staple(60, 0), u = one_staple(60);
  ASSERT_EQ(z.system.spheres.size(), u.system.spheres.size());
  ASSERT_EQ(z.system.bonds.size(), u.system.bonds.size());
  for (std::size_t i = 0; i < u.system.spheres.size(); ++i)
    EXPECT_LT((z.system.spheres.x[i] - u.system.spheres.x[i]).norm(), 1e-15) << i;
  for (std::size_t k = 0; k < u.system.bonds.size(); ++k)
    EXPECT_LT((z.system.bonds[k].e1 - u.system.bonds[k].e1).norm(), 1e-15) << k;
}

// Tips in closed form: each leg turned about the crown axis x by half the twist, the left
// one by -twist/2 and the right one by +twist/2; the elbows keep the angle theta.
TEST(Builder, ZStapleLegsAreTurnedByHalfTheTwistEach) {
  for (double twist : {45.0, 90.0, 180.0}) {
    const double th = 60 * kPi / 180, h = 0.5 * twist * kPi / 180;
    const BuiltScene b = one_z_staple(60, twist);
    const Spheres& s = b.system.spheres;
    ASSERT_EQ(s.size(), 55u);
    const double drop = w * std::sin(th);
    const Vec3 tip_left(-l / 2 + w * std::cos(th), -drop * std::sin(h), -drop * std::cos(h));
    const Vec3 tip_right(l / 2 - w * std::cos(th), drop * std::sin(h), -drop * std::cos(h));
    EXPECT_LT((s.x[0] - tip_left).norm(), 1e-15) << twist;
    EXPECT_LT((s.x[54] - tip_right).norm(), 1e-15) << twist;
    for (int elbow : {13, 41}) {
      const Vec3 a = s.x[elbow - 1] - s.x[elbow], c = s.x[elbow + 1] - s.x[elbow];
      EXPECT_NEAR(std::acos(a.dot(c) / (a.norm() * c.norm())), th, 1e-9) << twist;
    }
  }
}

// Each leg bends about the normal of its own elbow plane: e1 of a leg's bonds is
// perpendicular to the crown axis and to that leg.
TEST(Builder, ZStapleLegSectionsFollowTheirElbowPlanes) {
  const BuiltScene b = one_z_staple(90, 90);
  const Spheres& s = b.system.spheres;
  const Vec3 left = (s.x[0] - s.x[13]).normalized(), right = (s.x[54] - s.x[41]).normalized();
  for (const Bond& bond : b.system.bonds) {
    const Vec3 e1 = s.q[bond.i] * bond.e1;
    EXPECT_NEAR(e1.dot(Vec3::UnitX()), 0, 1e-14);
    if (bond.j <= 13) {
      EXPECT_NEAR(e1.dot(left), 0, 1e-14) << bond.i;
    }
    if (bond.i >= 41) {
      EXPECT_NEAR(e1.dot(right), 0, 1e-14) << bond.i;
    }
  }
  EXPECT_NEAR(left.dot(right), 0, 1e-14) << "legs a quarter turn apart";
}

TEST(Builder, EmptyGroupIsRejectedWithItsName) {
  SceneSpec scene = test::random_staples(2, 0.01, 90, 1);
  GroupSpec g;
  g.name = "nothing_here";
  g.box_min = Vec3(1, 1, 1);
  g.box_max = Vec3(2, 2, 2);
  g.key = "groups[0].name";
  scene.places["groups[0]"] = KeyPlace{7, 1, false, "(table)"};
  scene.groups.push_back(g);
  try {
    build_scene(scene);
    FAIL() << "an empty group must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing_here"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("<test>:7:1: key 'groups[0].name'"), std::string::npos) << e.what();
  }
}

TEST(Builder, GroupBoxSelectsSpheresInside) {
  SceneSpec scene = test::scene_with_shape(test::paper_staple(90));
  PlacementSpec p;
  p.name = "A";
  p.shape = "staple";
  scene.particles.push_back(p);
  GroupSpec g;
  g.name = "left_half";
  g.box_min = Vec3(-1, -1, -1);
  g.box_max = Vec3(-1e-9, 1, 1);
  scene.groups.push_back(g);
  const BuiltScene b = build_scene(scene);
  // Left leg (14 spheres including the elbow) and the crown spheres with x < 0 (13 of 27 interior).
  EXPECT_EQ(b.groups.at("left_half").size(), 14u + 13u);
}

}  // namespace
}  // namespace tangle
