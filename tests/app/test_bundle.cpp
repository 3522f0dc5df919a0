// The bundle tensile test end to end on a small pile: every stage, its outputs and states; a
// run stopped by SIGTERM and resumed gives the uninterrupted run's series bit for bit; a pile
// state is pulled again; bad layouts are refused; the failure criterion on constructed curves.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli/sweep.hpp"
#include "protocols/bundle_test.hpp"
#include "protocols/run.hpp"
#include "protocols/scene.hpp"
#include "models/model.hpp"
#include "models/model_spec.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
#include "src/io/csv.hpp"
#include "src/io/process.hpp"
#include "src/io/state_file.hpp"
#include "src/io/stop_request.hpp"
#include "tests/app/bundle_scenes.hpp"
#include "tests/app/csv_table.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const std::string dir = (fs::temp_directory_path() / ("tangle_bundle_" + name)).string();
  fs::remove_all(dir);
  return dir;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The summary without its wall-time columns (which differ between runs).
std::map<std::string, double> physical_summary(const std::string& dir) {
  const test::Table t = test::read_csv(dir + "/bundle_summary.csv");
  EXPECT_EQ(t.size(), 1u);
  std::map<std::string, double> out;
  if (t.empty()) return out;
  for (const auto& [k, v] : t[0])
    if (k.rfind("wall_", 0) != 0) out[k] = v;
  return out;
}

TEST(BundleTest, SmallPileGoesThroughEveryStageWithItsOutputs) {
  const std::string dir = fresh_dir("stages");
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>"), dir), 0);
  for (const char* f : {"poured.state", "clawed.state", "checkpoint.state", "bundle_force.csv", "bundle_stages.csv",
                        "bundle_summary.csv", "bundle.pvd", "run.log"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  const test::Table force = test::read_csv(dir + "/bundle_force.csv");
  ASSERT_GE(force.size(), 2u);
  for (const auto& row : force)
    for (const auto& [k, v] : row) ASSERT_TRUE(std::isfinite(v)) << k;
  EXPECT_EQ(force.front().at("strain"), 0.0);
  for (std::size_t k = 1; k < force.size(); ++k) EXPECT_GT(force[k].at("strain"), force[k - 1].at("strain"));
  const auto s = physical_summary(dir);
  EXPECT_EQ(s.at("count"), 12.0);
  EXPECT_GT(s.at("packing_fraction"), 0.0);
  EXPECT_LT(s.at("packing_fraction"), 0.5);
  EXPECT_GT(s.at("strength_N"), 0.0);
  EXPECT_LE(s.at("strain_at_failure"), 0.3 + 1e-12);
  EXPECT_LT(s.at("max_overlap_over_d"), 0.5);
  // The force of each row is half the difference of the claws' reactions.
  for (const auto& row : force) EXPECT_NEAR(row.at("force_N"), 0.5 * (row.at("claw_B_N") - row.at("claw_A_N")), 1e-9);
  // One snapshot at the end of each settling stage, one per snapshot strain, one at the end.
  const std::string pvd = read_text(dir + "/bundle.pvd");
  EXPECT_NE(pvd.find("bundle_boundaries_000000.vtp"), std::string::npos);
}

// Killed while the claws go in, resumed from its checkpoint: the series and the summary are
// the uninterrupted run's, bit for bit.
TEST(BundleTest, RunStoppedBySigtermResumesBitForBit) {
  const std::string scene = fresh_dir("scene") + ".toml";
  { std::ofstream(scene) << kSmallPile; }
  const std::string whole = fresh_dir("whole"), stopped = fresh_dir("stopped");
  ASSERT_EQ(wait_process(start_process({TANGLE_EXECUTABLE, "run", scene, "--out", whole}, whole + ".log"), 300).exit_code, 0);

  const pid_t pid = start_process({TANGLE_EXECUTABLE, "run", scene, "--out", stopped}, stopped + ".log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(stopped + "/poured.state") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(stopped + "/poured.state"));
  kill(pid, SIGTERM);
  ASSERT_EQ(wait_process(pid, 120).exit_code, kExitInterrupted) << read_text(stopped + ".log");
  EXPECT_NE(read_text(stopped + "/run.log").find("tangle run --resume"), std::string::npos);
  ASSERT_EQ(wait_process(start_process({TANGLE_EXECUTABLE, "run", "--resume", stopped}, stopped + ".resumed.log"), 300)
                .exit_code,
            0)
      << read_text(stopped + ".resumed.log");

  EXPECT_EQ(read_text(whole + "/bundle_force.csv"), read_text(stopped + "/bundle_force.csv"));
  EXPECT_EQ(physical_summary(whole), physical_summary(stopped));
}

// A run that does not checkpoint (the pair test) keeps the signals' default action: SIGTERM
// ends it at once. A second SIGTERM ends a checkpointing run without waiting for its step.
TEST(BundleTest, SignalsEndRunsThatDoNotCheckpointAndASecondSignalEndsAnyRun) {
  const std::string pair = fresh_dir("pair_signal");
  const pid_t pair_pid = start_process({TANGLE_EXECUTABLE, "run", "--out", pair}, pair + ".log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pair_pid, SIGTERM);
  const ProcessEnd pair_end = wait_process(pair_pid, 10);
  EXPECT_FALSE(pair_end.timed_out);
  EXPECT_EQ(pair_end.exit_code, 128 + SIGTERM);

  const std::string scene = fresh_dir("scene_signal") + ".toml";
  { std::ofstream(scene) << kSmallPile; }
  const std::string bundle = fresh_dir("bundle_signal");
  const pid_t pid = start_process({TANGLE_EXECUTABLE, "run", scene, "--out", bundle}, bundle + ".log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(bundle + "/bundle_stages.csv") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGTERM);
  kill(pid, SIGTERM);
  const ProcessEnd end = wait_process(pid, 10);
  EXPECT_FALSE(end.timed_out);
  EXPECT_TRUE(end.exit_code == 128 + SIGTERM || end.exit_code == kExitInterrupted) << end.exit_code;
}

// A clawed pile saved by one run is pulled by another at another rate: no pour, no claws, and
// only the pull's wall time.
TEST(BundleTest, PileStateIsPulledAgainAtAnotherRate) {
  const std::string first = fresh_dir("first"), again = fresh_dir("again");
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>"), first), 0);
  const SceneSpec slower = load_scene_text(kSmallPile, "<small pile>", {"bundle_test.pull_speed=0.15"});
  ASSERT_EQ(run_job(slower, again, {OutputFolder::Fresh, first + "/clawed.state"}), 0);
  const std::string log = read_text(again + "/run.log");
  EXPECT_NE(log.find("from the pile state"), std::string::npos);
  EXPECT_EQ(log.find("poured pile:"), std::string::npos) << "the pour is not redone";
  EXPECT_EQ(physical_summary(again).at("packing_fraction"), physical_summary(first).at("packing_fraction"));
  EXPECT_EQ(physical_summary(again).at("pull_speed_m_s"), 0.15);
  // Its wall times are its own: no pour, no claws.
  const test::Table times = test::read_csv(again + "/bundle_summary.csv");
  EXPECT_EQ(times[0].at("wall_pour_s"), 0.0);
  EXPECT_EQ(times[0].at("wall_claws_s"), 0.0);
  EXPECT_EQ(times[0].at("wall_time_s"), times[0].at("wall_pull_s"));
  // A state of another pile is refused.
  const SceneSpec other = load_scene_text(kSmallPile, "<small pile>", {"bundle_test.count=11"});
  EXPECT_THROW(run_job(other, fresh_dir("other"), {OutputFolder::Fresh, first + "/clawed.state"}), InputError);
}

// A pull of another run's clawed pile, stopped by SIGTERM and resumed: the uninterrupted pull's
// series bit for bit (its tables count their own rows, not those of the run that made the pile).
TEST(BundleTest, PullOfAPileStateStoppedBySigtermResumesBitForBit) {
  const std::string scene = fresh_dir("from_scene") + ".toml";
  { std::ofstream(scene) << kSmallPile; }
  const std::string pile = fresh_dir("from_pile"), whole = fresh_dir("from_whole"), stopped = fresh_dir("from_stopped");
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>"), pile), 0);
  const std::vector<std::string> pull = {TANGLE_EXECUTABLE, "run", scene, "--from", pile + "/clawed.state",
                                         "--set", "bundle_test.pull_speed=0.1", "--out"};
  auto with_out = [&](const std::string& dir) {
    std::vector<std::string> args = pull;
    args.push_back(dir);
    return args;
  };
  ASSERT_EQ(wait_process(start_process(with_out(whole), whole + ".log"), 300).exit_code, 0) << read_text(whole + ".log");

  const pid_t pid = start_process(with_out(stopped), stopped + ".log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  auto force_rows = [&]() {
    const std::string text = read_text(stopped + "/bundle_force.csv");
    return std::count(text.begin(), text.end(), '\n');
  };
  while (force_rows() < 4 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGTERM);
  ASSERT_EQ(wait_process(pid, 120).exit_code, kExitInterrupted) << read_text(stopped + ".log");
  ASSERT_EQ(wait_process(start_process({TANGLE_EXECUTABLE, "run", "--resume", stopped}, stopped + ".resumed.log"), 300)
                .exit_code,
            0)
      << read_text(stopped + ".resumed.log");
  EXPECT_NE(read_text(stopped + "/run.log").find("resumed in the pull stage"), std::string::npos);
  EXPECT_EQ(read_text(whole + "/bundle_force.csv"), read_text(stopped + "/bundle_force.csv"));
  EXPECT_EQ(read_text(whole + "/bundle_states.csv"), read_text(stopped + "/bundle_states.csv"));
  EXPECT_EQ(physical_summary(whole), physical_summary(stopped));
}

// Claws lowered to the floor meet staples lying under their tips: those rods stop where they
// press a staple by claw_stop_overlap d; driven on, they crush it past the overlap limit.
TEST(BundleTest, RodThatMeetsAStapleItCannotPushAsideStopsAboveTheFloor) {
  const std::vector<std::string> to_floor = {"bundle_test.claw_insertion=\"lowered\"", "bundle_test.claw_clearance=0",
                                             "bundle_test.max_strain=0.02"};
  const std::string dir = fresh_dir("blocked");
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>", to_floor), dir), 0);
  const std::string log = read_text(dir + "/run.log");
  EXPECT_NE(log.find("rods stopped above the clearance"), std::string::npos) << log;
  EXPECT_LT(physical_summary(dir).at("max_overlap_over_d"), 0.5);
  std::vector<std::string> driven_on = to_floor;
  driven_on.push_back("bundle_test.claw_stop_overlap=0.99");
  EXPECT_THROW(run_job(load_scene_text(kSmallPile, "<small pile>", driven_on), fresh_dir("crushed")), InvariantError);
}

// Claws grown in place stand on the clearance above the floor through the whole pile and push
// the staples out of their volume: no sphere centre is left within a rod (its radius from the
// axis beside it, from the tip below it). A rod held back by a staple it cannot push aside
// (pressed by claw_stop_overlap d) keeps the radius it has, and the log names it.
TEST(BundleTest, GrownClawsStandInThePileWithNoStapleInside) {
  const std::string dir = fresh_dir("grown");
  const SceneSpec scene = load_scene_text(kSmallPile, "<small pile>", {"bundle_test.until=\"clawed\""});
  ASSERT_EQ(run_job(scene, dir), 0);
  const std::string log = read_text(dir + "/run.log");
  EXPECT_NE(log.find("rods grown in place"), std::string::npos) << log;
  BuiltScene pile = build_scene(scene);
  Model model(pile.system, model_spec(scene));
  StateReader in(dir + "/clawed.state");
  read_spheres(in, pile.system);
  model.read_state(in);
  const Spheres& s = pile.system.spheres;
  const BundleSpec b(*scene.table("bundle_test"));
  int rods = 0, full = 0, beside = 0;
  for (const auto& boundary : model.boundary_contacts()->boundaries()) {
    const auto* rod = dynamic_cast<const Rod*>(boundary.get());
    if (!rod) continue;
    ++rods;
    full += rod->radius() == b.claw_radius;
    if (rod->radius() < b.claw_radius) {
      EXPECT_NE(log.find(rod->name() + " at"), std::string::npos) << log;
    }
    EXPECT_NEAR(rod->bottom(), b.claw_clearance, 1e-12);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Vec3 e = s.x[i] - rod->position();
      const double distance = e.z() >= 0 ? Vec3(e.x(), e.y(), 0).norm() : e.norm();
      EXPECT_GT(distance, rod->radius()) << "sphere " << i << " inside " << rod->name();
      beside += distance < rod->radius() + s.radius[i];
    }
  }
  EXPECT_EQ(rods, 2 * b.claw_rods);
  EXPECT_GE(2 * full, rods) << "most rods reach their radius";
  EXPECT_GT(beside, 0) << "no staple touches the claws";
}

TEST(BundleTest, ClawsOutsideThePileAreRefusedNamingTheKey) {
  try {
    load_scene_text(kSmallPile, "<small pile>", {"bundle_test.claw_separation=40e-3"});
    FAIL() << "claws outside a 32 mm box were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bundle_test.claw_separation"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_scene_text(kSmallPile, "<small pile>", {"bundle_test.count=5000"}), InputError);
}

TEST(BundleTest, OutputFolderOfAnotherRunIsRefusedUnlessCleaned) {
  const std::string dir = fresh_dir("occupied");
  fs::create_directories(dir);
  { std::ofstream(dir + "/run.log") << "another run\n"; }
  { std::ofstream(dir + "/notes.txt") << "the user's\n"; }
  const SceneSpec scene = load_scene_text(kSmallPile, "<small pile>", {"bundle_test.max_strain=0.02"});
  try {
    run_job(scene, dir);
    FAIL() << "a folder holding another run was written to";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--clean"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_text(dir + "/run.log"), "another run\n");
  ASSERT_EQ(run_job(scene, dir, {OutputFolder::Clean, ""}), 0);
  EXPECT_NE(read_text(dir + "/run.log"), "another run\n");
  EXPECT_TRUE(fs::exists(dir + "/notes.txt")) << "cleaning removes only run outputs";
}

// A sweep over two seeds and two contact stiffnesses, one of which cannot carry the pile: every
// case has its row and folder, the failed ones their reason, and the statistics over the seeds
// are those of the cases that ran.
TEST(BundleSweep, SeedsAreAggregatedAndFailedCasesKeepTheirReason) {
  const std::string scene = fresh_dir("sweep_scene") + ".toml";
  { std::ofstream(scene) << kSmallPile; }
  SweepRequest r;
  r.scene_file = scene;
  r.params = {"contact.normal_stiffness=1e6,1e3", "seed=3,4"};
  r.sets = {"bundle_test.max_strain=0.05", "output.vtk=false"};
  r.out_dir = fresh_dir("sweep");
  r.jobs = 2;
  r.executable = TANGLE_EXECUTABLE;
  EXPECT_EQ(run_sweep(r), 1) << "two cases fail";
  const CsvRows rows = read_csv(r.out_dir + "/sweep_summary.csv");
  ASSERT_EQ(rows.rows.size(), 4u);
  std::vector<double> strengths;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::string status = rows.rows[k][rows.column("status")], reason = rows.rows[k][rows.column("reason")];
    EXPECT_TRUE(fs::exists(rows.rows[k][rows.column("folder")]));
    if (k < 2) {
      EXPECT_EQ(status, "ok");
      strengths.push_back(rows.number(k, "strength_N"));
    } else {
      EXPECT_EQ(status, "failed");
      EXPECT_NE(reason.find("overlap"), std::string::npos) << reason;
    }
  }
  const CsvRows seeds = read_csv(r.out_dir + "/sweep_over_seeds.csv");
  ASSERT_EQ(seeds.rows.size(), 2u);
  EXPECT_EQ(seeds.number(0, "seeds_ok"), 2.0);
  EXPECT_NEAR(seeds.number(0, "strength_N_mean"), 0.5 * (strengths[0] + strengths[1]), 1e-9 * strengths[0]);
  EXPECT_NEAR(seeds.number(0, "strength_N_max"), std::max(strengths[0], strengths[1]), 0);
  EXPECT_EQ(seeds.number(1, "seeds_ok"), 0.0);
  EXPECT_TRUE(std::isnan(seeds.number(1, "strength_N_mean"))) << "no figure where no seed ran";
}

// The failure criterion on constructed force curves: a sustained fall below the fraction of
// the peak fails from where it began; a short dip does not; a lost load path fails likewise.
TEST(BundleFailure, SustainedLossFailsShortDipsDoNot) {
  FailureWatch w{0.1, 0.25};
  double strain = 0;
  auto feed = [&](double force, bool connected, int rows) {
    bool failed = false;
    for (int k = 0; k < rows; ++k, strain += 0.01) failed = w.add(strain, force, connected);
    return failed;
  };
  EXPECT_FALSE(feed(5.0, true, 20));
  EXPECT_FALSE(feed(20.0, true, 1));  // the peak, at strain 0.20
  EXPECT_FALSE(feed(1.0, true, 20));  // a dip below 10 % over 0.20 of strain
  EXPECT_FALSE(feed(8.0, true, 5));   // it holds again
  const double fell = strain;
  EXPECT_FALSE(feed(1.0, true, 25));
  EXPECT_TRUE(feed(1.0, true, 1));    // 0.25 of strain below the fraction
  EXPECT_EQ(w.failure, BundleFailure::ForceLost);
  EXPECT_DOUBLE_EQ(w.strain_at_failure, fell);
  EXPECT_DOUBLE_EQ(w.peak, 20.0);
  EXPECT_NEAR(w.strain_at_peak, 0.20, 1e-12);

  FailureWatch path{0.1, 0.25};
  strain = 0;
  for (int k = 0; k < 10; ++k, strain += 0.01) path.add(strain, 10.0, true);
  bool failed = false;
  for (int k = 0; k < 30 && !failed; ++k, strain += 0.01) failed = path.add(strain, 10.0, false);
  EXPECT_TRUE(failed);
  EXPECT_EQ(path.failure, BundleFailure::PathLost);
}

// ---- the quasi-static pull -------------------------------------------------------------

/// A clawed pile of the small scene, settled by the default criteria and pulled only briefly
/// on the explicit path: its folder.
std::string clawed_small_pile(const std::string& name, const std::vector<std::string>& overrides = {}) {
  const std::string dir = fresh_dir(name);
  std::vector<std::string> o = {"bundle_test.max_strain=0.01", "bundle_test.settle_force=0.1",
                                "bundle_test.settle_energy=1e-3", "bundle_test.settle_time=4"};
  o.insert(o.end(), overrides.begin(), overrides.end());
  EXPECT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>", o), dir), 0);
  return dir;
}

std::vector<std::string> quasistatic_pull(const std::vector<std::string>& more = {}) {
  std::vector<std::string> o = {"solver.kind=quasistatic", "bundle_test.max_strain=0.03"};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

// The clawed pile is balanced where the explicit path left it (it was near an equilibrium), then
// pulled in increments; the force is the claws' reaction; neither the staples' mass (density
// x 100 with the weight kept) nor the pull speed changes the strength. (Rounding of m g may
// move an adaptive increment; the strength stays within the solver's tolerance.)
TEST(BundleQuasiStatic, ClawedPileIsPulledAndItsStrengthIgnoresMassAndRate) {
  const std::string pile = clawed_small_pile("qs_pile") + "/clawed.state";
  const std::string dir = fresh_dir("qs_pull"), heavy = fresh_dir("qs_heavy");
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>", quasistatic_pull()), dir, {OutputFolder::Fresh, pile}), 0);
  const auto s = physical_summary(dir);
  EXPECT_LT(s.at("handoff_motion_over_d"), 0.2);
  EXPECT_GT(s.at("handoff_motion_over_d"), 0.0);
  EXPECT_GT(s.at("strength_N"), 0.0);
  EXPECT_GT(s.at("increments"), 3.0);
  const test::Table force = test::read_csv(dir + "/bundle_force.csv");
  ASSERT_GE(force.size(), 4u);
  for (const auto& row : force) {
    EXPECT_NEAR(row.at("force_N"), 0.5 * (row.at("claw_B_N") - row.at("claw_A_N")), 1e-9 * s.at("strength_N"));
    for (const auto& [k, v] : row) ASSERT_TRUE(std::isfinite(v)) << k;
  }
  EXPECT_TRUE(fs::exists(dir + "/increments.csv"));
  EXPECT_NE(read_text(dir + "/run.log").find("handoff: the saved pile balanced"), std::string::npos);
  const std::vector<std::string> heavier_slower =
      quasistatic_pull({"materials.steel.density=785000", "bundle_test.pull_speed=0.02"});
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>", heavier_slower), heavy, {OutputFolder::Fresh, pile}), 0);
  EXPECT_NEAR(physical_summary(heavy).at("strength_N"), s.at("strength_N"), 1e-6 * s.at("strength_N"));
}

// KINSOL on the same increments from the same starts finds the Newton minimiser's strength.
TEST(BundleQuasiStatic, NewtonAndKinsolGiveTheSameBundleStrength) {
  const std::string pile = clawed_small_pile("qs_cross_pile") + "/clawed.state";
  const std::string dir = fresh_dir("qs_cross");
  const SceneSpec scene =
      load_scene_text(kSmallPile, "<small pile>", quasistatic_pull({"solver.cross_check=true", "bundle_test.max_strain=0.01"}));
  ASSERT_EQ(run_job(scene, dir, {OutputFolder::Fresh, pile}), 0);
  const auto s = physical_summary(dir);
  ASSERT_EQ(s.at("cross_check_peak_compared"), 1.0);
  EXPECT_NEAR(s.at("cross_check_strength_N"), s.at("strength_N"), 1e-6 * s.at("strength_N"));
}

// A stop signal ends a quasi-static pull within its current solve, in the balance of the pile
// as in the pull, with exit 3 and the rows written so far.
TEST(BundleQuasiStatic, StopSignalEndsThePullWithinASolve) {
  const std::string pile = clawed_small_pile("qs_stop_pile") + "/clawed.state";
  const SceneSpec pull = load_scene_text(kSmallPile, "<small pile>", quasistatic_pull());
  const std::string balancing = fresh_dir("qs_stop_balancing");
  request_stop(SIGTERM);
  const int code = run_job(pull, balancing, {OutputFolder::Fresh, pile});
  request_stop(0);
  EXPECT_EQ(code, kExitInterrupted);
  EXPECT_NE(read_text(balancing + "/run.log").find("stopped by signal 15 in a solve of an increment while balancing"),
            std::string::npos)
      << read_text(balancing + "/run.log");

  const std::string scene = fresh_dir("qs_stop_scene") + ".toml";
  { std::ofstream(scene) << kSmallPile; }
  const std::string pulling = fresh_dir("qs_stop_pulling");
  const pid_t pid = start_process({TANGLE_EXECUTABLE, "run", scene, "--out", pulling, "--from", pile, "--set",
                                   "solver.kind=quasistatic", "--set", "bundle_test.max_strain=0.3"},
                                  pulling + ".log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(pulling + "/bundle_force.csv") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGTERM);
  ASSERT_EQ(wait_process(pid, 120).exit_code, kExitInterrupted) << read_text(pulling + ".log");
  EXPECT_NE(read_text(pulling + "/run.log").find("the force series so far is in"), std::string::npos);
  EXPECT_GE(test::read_csv(pulling + "/bundle_force.csv").size(), 1u);
  EXPECT_FALSE(fs::exists(pulling + "/bundle_summary.csv"));
}

// Without a pile state, a quasi-static bundle run first pours and claws its pile on the explicit
// path in OUT/pile, a run that stops there (bundle_test.until = "clawed"), then pulls it: the
// same strength as a pull of that pile's clawed.state given with --from.
TEST(BundleQuasiStatic, WithoutAPileStateTheExplicitStagesMakeOneFirst) {
  std::vector<std::string> sets = quasistatic_pull({"bundle_test.max_strain=0.01", "bundle_test.settle_force=0.1",
                                                    "bundle_test.settle_energy=1e-3", "bundle_test.settle_time=4"});
  const std::string dir = fresh_dir("qs_one_command"), again = fresh_dir("qs_one_command_again");
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>", sets), dir), 0);
  const std::string pile = dir + "/pile";
  ASSERT_TRUE(fs::exists(pile + "/clawed.state"));
  EXPECT_FALSE(fs::exists(pile + "/bundle_summary.csv")) << "the pile's run ends with the clawed pile";
  EXPECT_NE(read_text(pile + "/run.log").find("bundle_test.until = \"clawed\""), std::string::npos);
  const double strength = physical_summary(dir).at("strength_N");
  EXPECT_GT(strength, 0.0);
  ASSERT_EQ(run_job(load_scene_text(kSmallPile, "<small pile>", sets), again, {OutputFolder::Fresh, pile + "/clawed.state"}),
            0);
  EXPECT_NEAR(physical_summary(again).at("strength_N"), strength, 1e-9 * strength);
}

// The quasi-static path pulls a clawed pile only, and a pile saved before it settled is a
// diagnosis (exit 1) naming the sphere that moved and its staple's speed in the saved state, not
// a strength.
TEST(BundleQuasiStatic, OnlyASettledClawedPileIsPulled) {
  const SceneSpec pull = load_scene_text(kSmallPile, "<small pile>", quasistatic_pull());
  const std::string settled = clawed_small_pile("qs_poured");
  EXPECT_THROW(run_job(pull, fresh_dir("qs_from_poured"), {OutputFolder::Fresh, settled + "/poured.state"}), InputError);
  const std::string unsettled = clawed_small_pile("qs_unsettled", {"bundle_test.settle_time=0.05"});
  // The stage that did not settle names the staple least in balance: its net force is the
  // largest the warning states.
  const std::string log = read_text(unsettled + "/run.log");
  const std::size_t warning = log.find("did not settle");
  ASSERT_NE(warning, std::string::npos) << log;
  const std::string line = log.substr(warning, log.find('\n', warning) - warning);
  double largest = 0, fx = 0, fy = 0, fz = 0;
  const std::size_t stated = line.rfind("net force ", line.find(" W (limit "));
  ASSERT_EQ(std::sscanf(line.c_str() + stated, "net force %lf W (limit", &largest), 1) << line;
  const std::size_t vector = line.find("net force (");
  ASSERT_NE(vector, std::string::npos) << line;
  ASSERT_EQ(std::sscanf(line.c_str() + vector, "net force (%lf, %lf, %lf) W", &fx, &fy, &fz), 3) << line;
  EXPECT_NEAR(std::sqrt(fx * fx + fy * fy + fz * fz), largest, 0.01 * largest) << line;
  EXPECT_NE(line.find("on staple '"), std::string::npos) << line;
  try {
    run_job(pull, fresh_dir("qs_from_unsettled"), {OutputFolder::Fresh, unsettled + "/clawed.state"});
    FAIL() << "a pile saved before it settled was pulled";
  } catch (const InvariantError& e) {
    EXPECT_NE(std::string(e.what()).find("not near an equilibrium"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sphere"), std::string::npos) << e.what();
    // ... and how fast that staple still moved where the explicit path saved it.
    const std::string what = e.what();
    const std::size_t stated = what.find("moved at ");
    ASSERT_NE(stated, std::string::npos) << what;
    double speed = 0;
    ASSERT_EQ(std::sscanf(what.c_str() + stated, "moved at %lf m/s", &speed), 1) << what;
    EXPECT_GT(speed, 0.0) << what;
  }
}

}  // namespace
}  // namespace tangle
