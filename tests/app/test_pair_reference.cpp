// Regression guard: the pair test on both paths (explicit; quasi-static with Newton and with
// KINSOL) at theta 90 and 60, mu 0 and 0.3, against the strengths recorded in
// data/pair_strength_reference.csv before the protocols, terms and layers were introduced
// (validated then against closed forms and the other path: validation/report). A change that
// moves any of them is a change of behaviour and must be stated and justified as such.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "tests/app/csv_table.hpp"
#include "tests/app/pair_reference.hpp"

namespace tangle {
namespace {

using test::ReferenceCase;
using test::reference_cases;

class PairReference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(PairReference, StrengthSnapsAndWorkAreUnchanged) {
  const ReferenceCase& c = GetParam();
  std::vector<std::string> overrides = {"output.vtk=false", "output.plots=false", "solver.kind=\"" + c.kind + "\"",
                                        "shapes.staple.theta=" + c.theta, "contact.friction=" + c.mu,
                                        "contact.normal_stiffness=" + c.normal_stiffness};
  if (c.kind == "quasistatic") overrides.push_back("solver.nonlinear=\"" + c.nonlinear + "\"");
  const std::string out = (std::filesystem::temp_directory_path() / ("tangle_reference_" + c.name())).string();
  std::filesystem::remove_all(out);
  const SceneSpec scene = load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml", overrides);
  ASSERT_EQ(run_job(scene, out), 0);
  const test::Table summary = test::read_csv(out + "/pair_summary.csv");
  ASSERT_EQ(summary.size(), 1u);
  const auto& s = summary[0];
  EXPECT_NEAR(s.at("strength_N"), c.strength, 1e-9 * c.strength);
  EXPECT_NEAR(s.at("u_at_peak_over_l"), c.u_at_peak, 1e-9 * c.u_at_peak);
  EXPECT_NEAR(s.at("first_snap_force_N"), c.first_snap_force, 1e-9 * c.first_snap_force);
  EXPECT_EQ(s.at("snaps"), c.snaps);
  EXPECT_EQ(s.at(c.kind == "explicit" ? "steps" : "iterations"), c.work);
}

INSTANTIATE_TEST_SUITE_P(ValidationRecorded, PairReference, ::testing::ValuesIn(reference_cases()),
                         [](const ::testing::TestParamInfo<ReferenceCase>& info) { return info.param.name(); });

}  // namespace
}  // namespace tangle
