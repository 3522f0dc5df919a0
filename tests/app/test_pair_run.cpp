// The pair-strength run end to end: the force rises, peaks, drops, and B is released.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "tests/app/csv_table.hpp"
#include "tests/app/pair_reference.hpp"

namespace tangle {
namespace {

using test::read_csv;

// The strengths below are those recorded for the same cases (data/pair_strength_reference.csv,
// held to 1e-9 as regression values by PairReference); here within 1e-3, the size of a change
// of the physics, since a run is deterministic.
constexpr double kRecordedTolerance = 1e-3;

TEST(PairRun, ForceRisesPeaksAndDropsAndBIsReleased) {
  const std::string out = (std::filesystem::temp_directory_path() / "tangle_test_pair_run").string();
  std::filesystem::remove_all(out);
  const SceneSpec scene = load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml",
                                          {"output.vtk=false", "output.plots=false"});
  ASSERT_EQ(run_job(scene, out), 0);
  const auto series = read_csv(out + "/pair_force.csv");
  const auto summary = read_csv(out + "/pair_summary.csv");
  ASSERT_EQ(summary.size(), 1u);
  ASSERT_GT(series.size(), 20u);
  const double peak = summary[0].at("strength_N"), u_peak = summary[0].at("u_at_peak_m");
  const test::ReferenceCase recorded = test::recorded_case("explicit", "", "90", "0.3");
  EXPECT_NEAR(peak / recorded.strength, 1.0, kRecordedTolerance);
  EXPECT_NEAR(summary[0].at("u_at_peak_over_l") / recorded.u_at_peak, 1.0, kRecordedTolerance);
  EXPECT_EQ(summary[0].at("released"), 1.0);
  // Rise: the force grows from zero over the first part of the curve.
  EXPECT_NEAR(series.front().at("force_N"), 0.0, 1e-3 * peak);
  double before = 0;
  for (const auto& row : series)
    if (row.at("u_m") < 0.5 * u_peak) before = std::max(before, row.at("force_N"));
  EXPECT_GT(before, 0.05 * peak);
  EXPECT_LT(before, peak);
  // Drop: after the peak the force falls to a small fraction of it, B latched to A or C no more.
  EXPECT_LT(std::abs(series.back().at("force_N")), 0.3 * peak);
  EXPECT_EQ(series.back().at("B_latched"), 0.0);
  EXPECT_EQ(series.front().at("B_latched"), 1.0);
  EXPECT_GT(series.back().at("u_m"), u_peak);
  EXPECT_GE(summary[0].at("snaps"), 1.0);
  EXPECT_TRUE(std::filesystem::exists(out + "/run.log"));
  EXPECT_TRUE(std::filesystem::exists(out + "/scene.resolved.toml"));
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

// At theta = 60 deg the legs first touch only after u/l ~ 0.02, later than the release
// extension after the clamps' start-up transient: B must not count as released before it has
// carried any load.
TEST(PairRun, BIsNotReleasedBeforeItIsEngaged) {
  const std::string out = (std::filesystem::temp_directory_path() / "tangle_test_pair_run_60").string();
  std::filesystem::remove_all(out);
  const SceneSpec scene = load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml",
                                          {"output.vtk=false", "output.plots=false", "shapes.staple.theta=60",
                                           "contact.friction=0"});
  ASSERT_EQ(run_job(scene, out), 0);
  const auto summary = read_csv(out + "/pair_summary.csv");
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].at("released"), 1.0);
  // B was loaded by the legs to the recorded strength, not released after the start-up transient.
  const test::ReferenceCase recorded = test::recorded_case("explicit", "", "60", "0");
  EXPECT_NEAR(summary[0].at("strength_N") / recorded.strength, 1.0, kRecordedTolerance);
  EXPECT_NEAR(summary[0].at("u_at_peak_over_l") / recorded.u_at_peak, 1.0, kRecordedTolerance);
}

}  // namespace
}  // namespace tangle

namespace tangle {
namespace {

// At theta = 20 deg the first touch is a grazing leg crossing that kicks B sideways, and contact
// stays open for a while with B still threaded through A and C: the strength must be the peak
// B carries by contact (the experiment's closed staples hold about 37 N), on both paths and
// alike, not the clamps' start-up transient, and B must stay latched until its strength is past.
TEST(PairRun, ClosedStapleIsHeldByContactOnBothPaths) {
  std::map<std::string, std::map<std::string, double>> summaries;
  for (const std::string kind : {"explicit", "quasistatic"}) {
    const std::string out = (std::filesystem::temp_directory_path() / ("tangle_test_pair_run_20_" + kind)).string();
    std::filesystem::remove_all(out);
    const SceneSpec scene =
        load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml",
                        {"output.vtk=false", "output.plots=false", "shapes.staple.theta=20", "solver.kind=\"" + kind + "\""});
    ASSERT_EQ(run_job(scene, out), 0) << kind;
    const auto summary = read_csv(out + "/pair_summary.csv");
    ASSERT_EQ(summary.size(), 1u);
    summaries[kind] = summary[0];
    const double u_peak = summary[0].at("u_at_peak_m");
    for (const auto& row : read_csv(out + "/pair_force.csv")) {
      if (row.at("u_m") != u_peak) continue;
      EXPECT_EQ(row.at("B_carries_load"), 1.0) << kind;
      EXPECT_EQ(row.at("B_latched"), 1.0) << kind;
    }
    EXPECT_GT(summary[0].at("u_at_peak_over_l"), 0.2) << kind << ": the peak is after the threaded stretch";
    EXPECT_EQ(summary[0].at("released"), 1.0) << kind;
  }
  EXPECT_GT(summaries["quasistatic"].at("strength_N"), 20.0);
  EXPECT_NEAR(summaries["explicit"].at("strength_N") / summaries["quasistatic"].at("strength_N"), 1.0, 0.03);
}

}  // namespace
}  // namespace tangle
