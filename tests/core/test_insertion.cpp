#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>

#include "src/build/builder.hpp"
#include "src/build/insertion.hpp"
#include "src/core/errors.hpp"
#include "tests/core/scene_fixtures.hpp"

namespace tangle {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double d = 0.45e-3, r = 0.5 * d;
constexpr double kArea = 0.48e-3 * 0.43e-3;  // the paper staple's wire section [m^2]

SceneSpec scene_of(const ShapeSpec& shape, const std::vector<PlacementSpec>& placements) {
  SceneSpec scene = test::scene_with_shape(shape);
  scene.particles = placements;
  return scene;
}

InsertionOptions options_for(const Box& region, int count, std::uint64_t seed = 7) {
  InsertionOptions options;
  options.region = region;
  options.count = count;
  options.seed = seed;
  return options;
}

// Dense enough (about the bundle test's number density) that unchecked draws would overlap.
TEST(Insertion, LeavesNoOverlapAndEverySphereInside) {
  const ShapeSpec staple = test::paper_staple(90);
  InsertionOptions options = options_for(Box{Vec3(-0.01, 0.02, 0.005), Vec3(0.02, 0.045, 0.025)}, 150);
  options.gap = 0.05e-3;
  options.wall_gap = 0.02e-3;
  const std::vector<PlacementSpec> placements = insert_particles(staple, options);
  ASSERT_EQ(placements.size(), 150u);
  std::set<std::string> names;
  for (const PlacementSpec& p : placements) names.insert(p.name);
  EXPECT_EQ(names.size(), 150u);

  const BuiltScene built = build_scene(scene_of(staple, placements));
  const Spheres& s = built.system.spheres;
  const double tolerance = 1e-12 * d;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(s.x[i][a] - r - options.wall_gap, options.region.min[a] - tolerance) << "sphere " << i;
      EXPECT_LE(s.x[i][a] + r + options.wall_gap, options.region.max[a] + tolerance) << "sphere " << i;
    }
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      if (s.particle[i] == s.particle[j]) continue;
      ASSERT_GE((s.x[j] - s.x[i]).norm(), d + options.gap - tolerance) << "spheres " << i << ", " << j;
    }
  }
}

TEST(Insertion, SameSeedSamePlacementsAnotherSeedOthers) {
  const ShapeSpec staple = test::paper_staple(60);
  const Box region{Vec3::Zero(), Vec3(0.04, 0.03, 0.02)};
  const std::vector<PlacementSpec> a = insert_particles(staple, options_for(region, 40, 11));
  const std::vector<PlacementSpec> b = insert_particles(staple, options_for(region, 40, 11));
  const std::vector<PlacementSpec> c = insert_particles(staple, options_for(region, 40, 12));
  ASSERT_EQ(a.size(), 40u);
  ASSERT_EQ(c.size(), 40u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].position, b[k].position) << k;
    EXPECT_EQ(a[k].rotation_deg, b[k].rotation_deg) << k;
    EXPECT_NE(a[k].position, c[k].position) << k;
    EXPECT_NE(a[k].rotation_deg, c[k].rotation_deg) << k;
  }
}

// The draws come from the engine's raw output, which the standard fixes, so a seed gives
// these placements on every platform (to the rounding of the trigonometric functions). The
// values were recorded from this implementation: a change means the stream of draws changed,
// and with it every seeded pile.
TEST(Insertion, SeedGivesRecordedPlacements) {
  const std::vector<PlacementSpec> p =
      insert_particles(test::paper_staple(60), options_for(Box{Vec3::Zero(), Vec3(0.04, 0.03, 0.02)}, 2, 11));
  ASSERT_EQ(p.size(), 2u);
  const Vec3 position[2] = {Vec3(0.007746065225728219, 0.011097560685964361, 0.017262501073805593),
                            Vec3(0.0081279747159765849, 0.022209434417580172, 0.008760768416268102)};
  const Vec3 rotation[2] = {Vec3(-71.633556600934298, 31.955605497839851, -52.037640026891168),
                            Vec3(9.4520195857212119, 116.84811189982703, -71.741027175394947)};
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT((p[k].position - position[k]).norm(), 1e-15) << k;
    EXPECT_LT((p[k].rotation_deg - rotation[k]).norm(), 1e-11) << k;
  }
}

/// The number placed, read from the message "placed K of TOTAL particles"; -1 when absent.
int placed_in_message(const std::string& message, int total) {
  std::smatch m;
  const std::regex placed("placed ([0-9]+) of " + std::to_string(total) + " particles");
  return std::regex_search(message, m, placed) ? std::stoi(m[1]) : -1;
}

TEST(Insertion, TooManyForTheRegionThrowsWithTheCounts) {
  InsertionOptions options = options_for(Box{Vec3::Zero(), Vec3(0.02, 0.02, 0.02)}, 400);
  options.attempts_per_particle = 300;
  try {
    insert_particles(test::paper_staple(90), options);
    FAIL() << "400 staples do not fit in a 20 mm cube";
  } catch (const InputError& e) {
    const std::string message = e.what();
    const int placed = placed_in_message(message, 400);
    EXPECT_GT(placed, 0) << message;
    EXPECT_LT(placed, 400) << message;
    EXPECT_NE(message.find("[0, 0, 0] to [0.02, 0.02, 0.02] m"), std::string::npos) << message;
    EXPECT_NE(message.find("larger region or fewer particles"), std::string::npos) << message;
  }
}

TEST(Insertion, RegionSmallerThanTheParticleThrows) {
  InsertionOptions options = options_for(Box{Vec3::Zero(), Vec3(5e-3, 5e-3, 5e-3)}, 2);
  options.attempts_per_particle = 1000;
  try {
    insert_particles(test::paper_staple(90), options);
    FAIL() << "a 12 mm staple does not fit in a 5 mm cube";
  } catch (const InputError& e) {
    EXPECT_EQ(placed_in_message(e.what(), 2), 0) << e.what();
  }
}

TEST(Insertion, BadOptionsAreInputErrors) {
  const ShapeSpec staple = test::paper_staple(90);
  const Box region{Vec3::Zero(), Vec3(0.1, 0.1, 0.1)};
  InsertionOptions negative_count = options_for(region, -1);
  InsertionOptions flat_region = options_for(Box{Vec3::Zero(), Vec3(0.1, 0.1, 0)}, 1);
  InsertionOptions negative_gap = options_for(region, 1);
  negative_gap.gap = -1e-4;
  InsertionOptions no_attempts = options_for(region, 1);
  no_attempts.attempts_per_particle = 0;
  for (const InsertionOptions& o : {negative_count, flat_region, negative_gap, no_attempts})
    EXPECT_THROW(insert_particles(staple, o), InputError);
  EXPECT_TRUE(insert_particles(staple, options_for(region, 0)).empty());
}

/// 2000 staples in a region large enough that almost every draw is kept.
const std::vector<PlacementSpec>& dilute_staples() {
  static const std::vector<PlacementSpec> placements =
      insert_particles(test::paper_staple(90), options_for(Box{Vec3::Zero(), Vec3(2, 1, 1)}, 2000, 3));
  return placements;
}

// On SO(3) with the Haar measure every entry of the rotation matrix has mean 0 and mean
// square 1/3; each is checked to four standard errors (columns 0 and 2 are the crown axis
// and the legs' direction).
TEST(Insertion, OrientationsAreUniform) {
  const std::vector<PlacementSpec>& placements = dilute_staples();
  const double n = static_cast<double>(placements.size());
  Mat3 mean = Mat3::Zero(), mean_square = Mat3::Zero();
  for (const PlacementSpec& p : placements) {
    const double angle = p.rotation_deg.norm() * kPi / 180;
    const Mat3 R = angle > 0 ? Eigen::AngleAxisd(angle, p.rotation_deg.normalized()).toRotationMatrix() : Mat3::Identity();
    mean += R / n;
    mean_square += R.cwiseProduct(R) / n;
  }
  const double se_mean = std::sqrt(1.0 / 3.0 / n);                  // variance 1/3
  const double se_square = std::sqrt((1.0 / 5.0 - 1.0 / 9.0) / n);  // E[u^4] = 1/5 on the sphere
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(mean(i, j), 0, 4 * se_mean) << "R(" << i << ", " << j << ")";
      EXPECT_NEAR(mean_square(i, j), 1.0 / 3.0, 4 * se_square) << "R(" << i << ", " << j << ")";
    }
}

// Positions uniform over the region: each quarter of every axis holds a quarter of the
// particles (to four binomial standard deviations) and the standard deviation is that of a
// uniform distribution, L / sqrt(12), to within the particle's size over L and sampling.
TEST(Insertion, PositionsAreUniformOverTheRegion) {
  const std::vector<PlacementSpec>& placements = dilute_staples();
  const double n = static_cast<double>(placements.size());
  const Vec3 size(2, 1, 1);
  for (int a = 0; a < 3; ++a) {
    double quarters[4] = {0, 0, 0, 0}, sum = 0, sum2 = 0;
    for (const PlacementSpec& p : placements) {
      const double x = p.position[a];
      quarters[std::clamp(static_cast<int>(4 * x / size[a]), 0, 3)] += 1;
      sum += x;
      sum2 += x * x;
    }
    for (double q : quarters) EXPECT_NEAR(q, n / 4, 4 * std::sqrt(n * 0.25 * 0.75)) << "axis " << a;
    const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
    EXPECT_NEAR(sd / (size[a] / std::sqrt(12.0)), 1, 0.05) << "axis " << a;
  }
}

ShapeSpec rod(double length) {
  ShapeSpec shape = test::paper_staple(90);
  shape.name = "rod";
  shape.kind = "rod";
  shape.values = ValueTable();
  shape.values.set("length", length);
  return shape;
}

/// Rods of `length` along x at the given heights z [m], one per height, 1 mm apart in y.
SceneSpec rods_at(double length, const std::vector<double>& heights) {
  std::vector<PlacementSpec> placements;
  for (std::size_t k = 0; k < heights.size(); ++k) {
    PlacementSpec p;
    p.name = "rod" + std::to_string(k);
    p.shape = "rod";
    p.position = Vec3(0.01, 1e-3 * (k + 1), heights[k]);
    placements.push_back(p);
  }
  return scene_of(rod(length), placements);
}

// Six 10 mm rods lying on the floor of a 20 x 10 mm container: the pile is one sphere
// diameter high, so phi = 6 A L / (20 mm * 10 mm * d).
TEST(Packing, FractionOfRodsLyingOnTheFloor) {
  const double floor = 2e-3, L = 10e-3;
  const Box container{Vec3(0, 0, floor), Vec3(0.02, 0.01, 0.03)};
  const SceneSpec scene = rods_at(L, std::vector<double>(6, floor + r));
  const System system = build_scene(scene).system;
  EXPECT_NEAR(wire_volume(system, scene), 6 * kArea * L, 1e-12 * kArea * L);
  EXPECT_NEAR(pile_height(system.spheres, container), d, 1e-15);
  const double expected = 6 * kArea * L / (0.02 * 0.01 * d);  // 0.1376
  EXPECT_NEAR(packing_fraction(system, scene, container), expected, 1e-12);
  EXPECT_NEAR(expected, 0.1376, 1e-12);
}

TEST(Packing, WireVolumeOfStaplesIsSectionTimesBackbone) {
  const double l = 12.27e-3, w = 5.78e-3;
  const SceneSpec scene = test::random_staples(5, 0.05, 60, 3);
  const System system = build_scene(scene).system;
  EXPECT_NEAR(wire_volume(system, scene), 5 * kArea * (l + 2 * w), 1e-12 * kArea * l);
}

// Nineteen rods on the floor and one far above: the top rod holds 5 % of the spheres, so at
// the fraction 0.95 the pile is the floor layer, one diameter high; a second rod above
// raises it to their top.
TEST(Packing, PileHeightIgnoresAFewSpheresAbove) {
  const double floor = -1e-3, above = 0.02;
  const Box container{Vec3(0, 0, floor), Vec3(0.02, 0.03, 0.05)};
  std::vector<double> heights(19, floor + r);
  heights.push_back(above);
  const Spheres one_above = build_scene(rods_at(10e-3, heights)).system.spheres;
  EXPECT_NEAR(pile_height(one_above, container), d, 1e-15);
  EXPECT_NEAR(pile_height(one_above, container, 1.0), above + r - floor, 1e-15);
  heights[0] = above;
  const Spheres two_above = build_scene(rods_at(10e-3, heights)).system.spheres;
  EXPECT_NEAR(pile_height(two_above, container), above + r - floor, 1e-15);
}

/// Spheres of `layers` rods (24 spheres each) stacked one diameter apart on the floor at z.
Spheres stacked_rods(int layers, double floor) {
  std::vector<double> heights;
  for (int layer = 0; layer < layers; ++layer) heights.push_back(floor + r + layer * d);
  return build_scene(rods_at(10e-3, heights)).system.spheres;
}

// Twenty layers: 95 % of the spheres lie in the lowest 19 layers, whose top is 19 d above the
// floor. Twenty-five layers at the fraction 0.28: 0.28 * 600 spheres rounds to just above
// 168, the spheres of 7 layers, which must still give 7 layers.
TEST(Packing, PileHeightOfStackedLayers) {
  const double floor = 0.01;
  const Box container{Vec3(0, 0, floor), Vec3(0.02, 0.03, 0.05)};
  const Spheres twenty = stacked_rods(20, floor);
  EXPECT_NEAR(pile_height(twenty, container), 19 * d, 1e-15);
  EXPECT_NEAR(pile_height(twenty, container, 1.0), 20 * d, 1e-15);
  EXPECT_NEAR(pile_height(twenty, container, 0.5), 10 * d, 1e-15);
  EXPECT_THROW(pile_height(twenty, container, 0.0), InputError);
  EXPECT_NEAR(pile_height(stacked_rods(25, floor), container, 0.28), 7 * d, 1e-15);
}

}  // namespace
}  // namespace tangle
