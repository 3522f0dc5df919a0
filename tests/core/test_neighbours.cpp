#include <gtest/gtest.h>

#include <random>

#include "src/build/builder.hpp"
#include "src/core/neighbours.hpp"
#include "tests/core/scene_fixtures.hpp"

namespace tangle {
namespace {

TEST(Neighbours, MatchesBruteForceOnRandomStaplePackings) {
  for (unsigned seed : {1u, 2u, 3u}) {
    for (bool self_contact : {true, false}) {
      const SceneSpec scene = test::random_staples(40, 0.012, 30 + 30.0 * seed, seed);
      const BuiltScene built = build_scene(scene);
      const double skin = 0.1e-3;
      NeighbourList list(skin, self_contact);
      list.build(built.system);
      const auto reference = brute_force_pairs(built.system, skin, self_contact);
      EXPECT_EQ(list.pairs(), reference) << "seed " << seed << " self_contact " << self_contact;
      EXPECT_GT(reference.size(), 100u) << "the packing must be dense enough to have contacts";
    }
  }
}

TEST(Neighbours, SelfContactPairsAreListedOnlyWhenAllowed) {
  SceneSpec scene = test::scene_with_shape(test::paper_staple(10));
  PlacementSpec p;
  p.name = "closed";
  p.shape = "staple";
  scene.particles.push_back(p);
  // At theta = 10 deg the leg lies along the crown, about w sin(10) = 1.0 mm below it:
  // within a 0.6 mm skin of touching, so self-contact candidates exist.
  for (bool self_contact : {true, false}) {
    const BuiltScene built = build_scene(scene);
    NeighbourList list(0.6e-3, self_contact);
    list.build(built.system);
    EXPECT_EQ(list.pairs(), brute_force_pairs(built.system, 0.6e-3, self_contact));
    EXPECT_EQ(list.pairs().empty(), !self_contact);
    for (const auto& [i, j] : list.pairs()) EXPECT_FALSE(built.system.exclusions.excluded(i, j));
  }
}

TEST(Neighbours, ScatteredSpheresKeepTheGridSmall) {
  SceneSpec scene = test::random_staples(20, 0.02, 90, 9);
  scene.particles[0].position = Vec3(50, -30, 20);  // 50 m away: a sparse bounding box
  const BuiltScene built = build_scene(scene);
  NeighbourList list(0.05e-3);
  list.build(built.system);
  EXPECT_EQ(list.pairs(), brute_force_pairs(built.system, 0.05e-3));
}

TEST(Neighbours, RebuildsOnlyAfterHalfTheSkin) {
  SceneSpec scene = test::random_staples(5, 0.02, 90, 4);
  BuiltScene built = build_scene(scene);
  NeighbourList list(0.2e-3);
  EXPECT_TRUE(list.update(built.system));
  built.system.spheres.x[3].x() += 0.09e-3;
  EXPECT_FALSE(list.update(built.system));
  built.system.spheres.x[3].x() += 0.02e-3;
  EXPECT_TRUE(list.update(built.system));
  EXPECT_EQ(list.builds(), 2);
}

TEST(PairsWithin, MatchesAllPairsOnRandomAndScatteredPoints) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> points;
  for (int k = 0; k < 400; ++k) points.emplace_back(u(rng), 0.4 * u(rng), 0.3 * u(rng));
  points.emplace_back(5e3, -2e3, 1e3);  // far away: a sparse bounding box
  points.push_back(points[0]);          // a repeated point
  for (double radius : {0.03, 0.1, 0.5}) {
    std::vector<std::pair<int, int>> reference;
    for (int i = 0; i < static_cast<int>(points.size()); ++i)
      for (int j = i + 1; j < static_cast<int>(points.size()); ++j)
        if ((points[j] - points[i]).norm() <= radius) reference.emplace_back(i, j);
    EXPECT_EQ(pairs_within(points, radius), reference) << "radius " << radius;
    EXPECT_GT(reference.size(), 10u);
  }
  EXPECT_TRUE(pairs_within({}, 1.0).empty());
  EXPECT_TRUE(pairs_within({Vec3::Zero()}, 1.0).empty());
}

}  // namespace
}  // namespace tangle
