// Every numeric key of the shipped kinds of scene at the extremes a careless or hostile user
// can type: the scene is either accepted by `tangle check` (and then buildable within the
// work limits) or refused with an InputError naming that key, never another exception; and
// (label long) every accepted one runs to an end by itself, with no non-finite output.
#include <gtest/gtest.h>

#include <filesystem>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "protocols/run.hpp"
#include "tests/app/csv_table.hpp"
#include "protocols/scene.hpp"
#include "src/core/errors.hpp"
#include "src/io/process.hpp"
#include "src/scene/default_scene.hpp"

namespace tangle {
namespace {

const char* kSmallBundle = R"(
[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850.0
[shapes.staple]
kind = "staple"
theta = 60.0
[contact]
normal_stiffness = 1e6
[bundle_test]
shape = "staple"
count = 6
box = [32e-3, 16e-3, 8e-3]
weight_ratio = 1e7
claw_rods = 3
claw_separation = 20e-3
[solver]
mass_scale = 1e4
)";

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The scalar numeric keys of a resolved scene ("materials.steel.young_modulus",
/// "rods[0].radius"), read from its text: every key a user can set to a number.
std::vector<std::string> numeric_keys(const std::string& resolved_toml) {
  const std::regex table(R"(^\[([A-Za-z0-9_.]+)\]$)"), array_entry(R"(^\[\[([A-Za-z0-9_]+)\]\]$)"),
      number(R"(^([A-Za-z0-9_]+) = [-+0-9.eE]+(\s*#.*)?$)");
  std::map<std::string, int> entries;
  std::vector<std::string> keys;
  std::string prefix;
  std::istringstream lines(resolved_toml);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_match(line, m, table)) prefix = m[1].str() + ".";
    else if (std::regex_match(line, m, array_entry))
      prefix = m[1].str() + "[" + std::to_string(entries[m[1].str()]++) + "].";
    else if (std::regex_match(line, m, number))
      keys.push_back(prefix + m[1].str());
  }
  return keys;
}

const std::vector<std::string> kExtremes = {"nan", "inf", "-inf", "1e308", "-1e308", "1e-308",
                                           "5e-324", "0", "-0.0", "-1", "1e29", "4294967297"};

void expect_accepted_or_refused_by_key(const std::string& text, const std::string& name) {
  const std::vector<std::string> keys = numeric_keys(load_scene_text(text, name).resolved_toml);
  ASSERT_GT(keys.size(), 15u) << name;
  const std::vector<std::string>& extremes = kExtremes;
  for (const std::string& key : keys)
    for (const std::string& value : extremes) {
      SCOPED_TRACE(name + ": " + key + " = " + value);
      try {
        check_job(load_scene_text(text, name, {key + "=" + value}));
      } catch (const InputError& e) {
        // A refusal of the work names the keys that set its length by their names.
        const std::string message = e.what(), leaf = key.substr(key.rfind('.') + 1);
        const bool work_refused = message.find("solver.max_steps") != std::string::npos ||
                                  message.find("solver.max_spheres") != std::string::npos;
        EXPECT_TRUE(message.find(key) != std::string::npos || (work_refused && message.find(leaf) != std::string::npos))
            << message;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not an input error: " << e.what();
      }
    }
}

TEST(HostileInput, PairSceneKeysAtTheirExtremesAreAcceptedOrRefusedByName) {
  expect_accepted_or_refused_by_key(default_scene_text(), "<default>");
}

TEST(HostileInput, BundleSceneKeysAtTheirExtremesAreAcceptedOrRefusedByName) {
  expect_accepted_or_refused_by_key(kSmallBundle, "<small bundle>");
}

TEST(HostileInput, DynamicsSceneKeysAtTheirExtremesAreAcceptedOrRefusedByName) {
  const std::string path = std::string(TANGLE_SOURCE_DIR) + "/configs/examples/staples_in_box.toml";
  expect_accepted_or_refused_by_key(file_text(path), path);
}

// A duration shorter than 200 steps is simulated as asked, in whole steps: the series ends at
// the step count nearest to duration / dt, with one row per step.
TEST(HostileInput, ShortDurationIsSimulatedInWholeStepsWithoutAHiddenMinimum) {
  const std::string path = std::string(TANGLE_SOURCE_DIR) + "/configs/examples/staples_in_box.toml";
  const std::string dir = (std::filesystem::temp_directory_path() / "tangle_short_duration").string();
  std::filesystem::remove_all(dir);
  const SceneSpec scene =
      load_scene_text(file_text(path), path, {"solver.duration=1e-6", "output.vtk=false", "output.plots=false"});
  ASSERT_EQ(run_job(scene, dir), 0);
  const auto rows = test::read_csv(dir + "/dynamics.csv");
  ASSERT_GE(rows.size(), 2u);
  const double dt = rows[1].at("time_s") - rows[0].at("time_s");
  const double steps = 1e-6 / dt;
  EXPECT_LT(steps, 200);
  EXPECT_EQ(rows.size(), static_cast<std::size_t>(std::lround(steps)) + 1);
  EXPECT_NEAR(rows.back().at("time_s"), 1e-6, 0.5 * dt + 1e-18);
}

/// Runs, as `tangle run` processes with a time limit, every extreme value of every numeric key
/// that `check` accepts, each shortened by `shorten`: each ends by itself with exit 0, 1 or 2,
/// and a run that succeeds writes no non-finite number.
void expect_accepted_extremes_run_cleanly(const std::string& text, const std::string& name,
                                          const std::vector<std::string>& shorten) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "tangle_hostile_runs";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene_file = (dir / "scene.toml").string();
  std::ofstream(scene_file) << text;
  std::vector<std::string> base = shorten;
  base.insert(base.end(), {"output.vtk=false", "output.plots=false"});
  int runs = 0;
  for (const std::string& key : numeric_keys(load_scene_text(text, name).resolved_toml))
    for (const std::string& value : kExtremes) {
      std::vector<std::string> sets = base;
      sets.push_back(key + "=" + value);
      try {
        check_job(load_scene_text(text, name, sets));
      } catch (const InputError&) {
        continue;  // refused by name: the test above
      }
      SCOPED_TRACE(name + ": " + key + " = " + value);
      const std::string out = (dir / ("run_" + std::to_string(runs++))).string();
      std::vector<std::string> argv = {TANGLE_EXECUTABLE, "run", scene_file, "--out", out};
      for (const std::string& set : sets) argv.insert(argv.end(), {"--set", set});
      const ProcessEnd end = wait_process(start_process(argv, out + ".console"), 600);
      ASSERT_FALSE(end.timed_out) << "no end within 600 s";
      EXPECT_TRUE(end.exit_code == 0 || end.exit_code == 1 || end.exit_code == 2) << "exit " << end.exit_code;
      if (end.exit_code != 0) continue;
      for (const auto& e : fs::directory_iterator(out))
        if (e.path().extension() == ".csv") {
          const std::string csv = file_text(e.path().string());
          EXPECT_EQ(csv.find("nan"), std::string::npos) << e.path();
          EXPECT_EQ(csv.find("inf"), std::string::npos) << e.path();
        }
    }
  EXPECT_GT(runs, 20) << name << ": most extremes of some keys are legitimate values";
}

TEST(LongHostileInput, AcceptedExtremesOfThePairSceneRunToAnEnd) {
  expect_accepted_extremes_run_cleanly(default_scene_text(), "<default>", {"pair_test.max_extension=0.02"});
}

TEST(LongHostileInput, AcceptedExtremesOfTheDynamicsSceneRunToAnEnd) {
  const std::string path = std::string(TANGLE_SOURCE_DIR) + "/configs/examples/staples_in_box.toml";
  expect_accepted_extremes_run_cleanly(file_text(path), path, {"solver.duration=2e-4"});
}

}  // namespace
}  // namespace tangle
