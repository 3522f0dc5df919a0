#include <gtest/gtest.h>

#include "src/analysis/staple_forces.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "tests/core/scene_fixtures.hpp"

namespace tangle::analysis {
namespace {

TEST(StapleForces, MeanAxialForceOverEachStaplesBonds) {
  SceneSpec scene = test::scene_with_shape(test::paper_staple(90));
  for (int k = 0; k < 2; ++k) {
    PlacementSpec p;
    p.name = "s" + std::to_string(k);
    p.shape = "staple";
    p.position = Vec3(0.05 * k, 0, 0);
    scene.particles.push_back(p);
  }
  const System system = build_scene(scene).system;
  ASSERT_EQ(system.bonds.size(), 108u);
  // Staple 0: bond b carries b (mean 26.5); staple 1: every bond compressed by 2.
  std::vector<double> axial(108, -2.0);
  for (int b = 0; b < 54; ++b) axial[b] = b;
  const std::vector<double> f = staple_forces(system, axial);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(f[0], 26.5);
  EXPECT_DOUBLE_EQ(f[1], -2.0);
  EXPECT_THROW(staple_forces(system, std::vector<double>(107, 1.0)), InvariantError);
  EXPECT_TRUE(staple_forces(System{}, {}).empty());
}

TEST(ForceDistribution, EqualForcesGiveTheDiagonal) {
  const ForceDistribution d = force_distribution(std::vector<double>(10, 3.0));
  EXPECT_DOUBLE_EQ(d.mean, 3.0);
  ASSERT_EQ(d.staple_fraction.size(), 11u);
  for (std::size_t k = 0; k <= 10; ++k) {
    EXPECT_NEAR(d.staple_fraction[k], k / 10.0, 1e-15);
    EXPECT_NEAR(d.force_fraction[k], k / 10.0, 1e-15);
  }
  EXPECT_DOUBLE_EQ(d.half_force_fraction, 0.5);
  EXPECT_EQ(d.fraction_below_mean, 0.0);
  EXPECT_EQ(d.x, std::vector<double>(10, 1.0));
}

TEST(ForceDistribution, OneStapleCarryingSevenTenths) {
  const ForceDistribution d = force_distribution({1, 7, 1, 1});
  EXPECT_DOUBLE_EQ(d.mean, 2.5);
  EXPECT_DOUBLE_EQ(d.fraction_below_mean, 0.75);
  const std::vector<double> staples{0, 0.25, 0.5, 0.75, 1}, force{0, 0.7, 0.8, 0.9, 1};
  ASSERT_EQ(d.force_fraction.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_DOUBLE_EQ(d.staple_fraction[k], staples[k]);
    EXPECT_NEAR(d.force_fraction[k], force[k], 1e-15);
  }
  EXPECT_DOUBLE_EQ(d.half_force_fraction, 0.25);
  ASSERT_EQ(d.x.size(), 4u);
  EXPECT_DOUBLE_EQ(d.x[0], 0.4);
  EXPECT_DOUBLE_EQ(d.x[3], 2.8);
  EXPECT_EQ(d.cdf, (std::vector<double>{0.25, 0.5, 0.75, 1}));
}

TEST(ForceDistribution, CompressedStaplesCarryNoTensileForce) {
  const ForceDistribution d = force_distribution({-5, 1, 3});
  EXPECT_DOUBLE_EQ(d.mean, -1.0 / 3);
  EXPECT_TRUE(d.x.empty()) << "no normalised forces without a positive mean";
  EXPECT_DOUBLE_EQ(d.fraction_below_mean, 1.0 / 3);
  ASSERT_EQ(d.force_fraction.size(), 4u);
  EXPECT_DOUBLE_EQ(d.force_fraction[1], 0.75);
  EXPECT_DOUBLE_EQ(d.force_fraction[2], 1.0);
  EXPECT_DOUBLE_EQ(d.force_fraction[3], 1.0);
  EXPECT_DOUBLE_EQ(d.half_force_fraction, 1.0 / 3);
  EXPECT_EQ(most_loaded({-5, 1, 3}, 1.0), (std::vector<int>{2, 1}));
}

TEST(MostLoaded, SmallestTopSetReachingTheShare) {
  EXPECT_EQ(most_loaded({1, 1, 1, 1}, 0.5), (std::vector<int>{0, 1})) << "an exact half, ties in index order";
  EXPECT_EQ(most_loaded({1, 1, 1}, 1.0 / 3), (std::vector<int>{0}));
  EXPECT_EQ(most_loaded({2, 5, 1, 4}, 0.5), (std::vector<int>{1, 3}));
  EXPECT_EQ(most_loaded({2, 5, 1, 4}, 0.75), (std::vector<int>{1, 3}));
  EXPECT_EQ(most_loaded({2, 5, 1, 4}, 0.8), (std::vector<int>{1, 3, 0}));
  EXPECT_THROW(most_loaded({1}, 0.0), InputError);
  EXPECT_THROW(most_loaded({1}, 1.5), InputError);
}

TEST(ForceDistribution, EmptyAndUnloaded) {
  for (const std::vector<double>& forces : {std::vector<double>{}, std::vector<double>{0, 0, 0}}) {
    const ForceDistribution d = force_distribution(forces);
    EXPECT_EQ(d.mean, 0.0);
    EXPECT_TRUE(d.x.empty());
    EXPECT_TRUE(d.cdf.empty());
    EXPECT_EQ(d.fraction_below_mean, 0.0);
    EXPECT_TRUE(d.staple_fraction.empty());
    EXPECT_TRUE(d.force_fraction.empty());
    EXPECT_EQ(d.half_force_fraction, 0.0);
    EXPECT_TRUE(most_loaded(forces, 0.5).empty());
  }
}

}  // namespace
}  // namespace tangle::analysis
