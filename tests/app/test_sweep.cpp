// `tangle sweep` through the binary, stopped and resumed: a signal to the sweep is passed on to
// its running case, which checkpoints; the summary shows the sweep so far; --resume keeps the
// case that ended, continues the interrupted one from its checkpoint and gives the
// uninterrupted sweep's figures; a folder holding a sweep is refused without --resume or
// --clean, and a resumed case folder holding another scene's run is refused.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "src/io/csv.hpp"
#include "src/io/process.hpp"
#include "src/io/stop_request.hpp"
#include "tests/app/bundle_scenes.hpp"
#include "tests/file_text.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;
using test::read_text;

std::string fresh_dir(const std::string& name) {
  const std::string dir = (fs::temp_directory_path() / ("tangle_sweep_" + name)).string();
  fs::remove_all(dir);
  return dir;
}

/// The command line of a two-seed sweep of the small pile into `out`, one case at a time.
std::vector<std::string> sweep_command(const std::string& scene, const std::string& out) {
  return {TANGLE_EXECUTABLE, "sweep", scene, "--param", "seed=3,4", "--jobs", "1", "--out", out,
          "--set", "bundle_test.max_strain=0.05", "--set", "output.vtk=false"};
}

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(SweepCommand, StoppedSweepResumesToTheUninterruptedFigures) {
  const std::string scene = fresh_dir("scene") + ".toml";
  { std::ofstream(scene) << kSmallPile; }
  const std::string whole = fresh_dir("whole"), stopped = fresh_dir("stopped");
  ASSERT_EQ(wait_process(start_process(sweep_command(scene, whole), whole + ".log"), 300).exit_code, 0)
      << read_text(whole + ".log");

  // Stopped once the second case has poured its pile: the first has ended by then.
  const pid_t pid = start_process(sweep_command(scene, stopped), stopped + ".log");
  const std::string second = stopped + "/seed=4";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(second + "/poured.state") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(second + "/poured.state"));
  kill(pid, SIGTERM);
  ASSERT_EQ(wait_process(pid, 120).exit_code, kExitInterrupted) << read_text(stopped + ".log");
  const CsvRows so_far = read_csv(stopped + "/sweep_summary.csv");
  ASSERT_EQ(so_far.rows.size(), 2u);
  EXPECT_EQ(so_far.rows[0][so_far.column("status")], "ok");
  EXPECT_EQ(so_far.rows[1][so_far.column("status")], "interrupted");
  EXPECT_TRUE(fs::exists(second + "/checkpoint.state"));
  EXPECT_NE(read_text(stopped + "/sweep.log").find("--resume"), std::string::npos);

  // The same command again is refused; with --resume it goes on.
  EXPECT_EQ(wait_process(start_process(sweep_command(scene, stopped), stopped + ".again.log"), 60).exit_code, 2);
  EXPECT_NE(read_text(stopped + ".again.log").find("--resume"), std::string::npos) << read_text(stopped + ".again.log");
  const std::string first_log = read_text(stopped + "/seed=3/run.log");
  ASSERT_EQ(
      wait_process(start_process(with(sweep_command(scene, stopped), {"--resume"}), stopped + ".resumed.log"), 300)
          .exit_code,
      0)
      << read_text(stopped + ".resumed.log");
  EXPECT_EQ(read_text(stopped + "/seed=3/run.log"), first_log) << "the case that ended is not run again";
  EXPECT_NE(read_text(second + "/run.log").find("resumed from"), std::string::npos);
  EXPECT_EQ(read_text(whole + "/seed=4/bundle_force.csv"), read_text(second + "/bundle_force.csv"));
  const CsvRows a = read_csv(whole + "/sweep_summary.csv"), b = read_csv(stopped + "/sweep_summary.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    EXPECT_EQ(b.rows[k][b.column("status")], "ok");
    EXPECT_EQ(a.rows[k][a.column("strength_N")], b.rows[k][b.column("strength_N")]);
  }
}

TEST(SweepCommand, ResumedCaseFolderOfAnotherSceneIsRefused) {
  const std::string scene = fresh_dir("other_scene") + ".toml";
  { std::ofstream(scene) << kSmallPile; }
  const std::string out = fresh_dir("other");
  // One case run, then the sweep resumed with another value of a key every case takes.
  const std::vector<std::string> one = {TANGLE_EXECUTABLE, "sweep", scene, "--param", "seed=3", "--out", out,
                                        "--set", "bundle_test.max_strain=0.02", "--set", "output.vtk=false"};
  ASSERT_EQ(wait_process(start_process(one, out + ".log"), 300).exit_code, 0) << read_text(out + ".log");
  const std::vector<std::string> changed = {TANGLE_EXECUTABLE, "sweep", scene, "--param", "seed=3", "--out", out,
                                            "--set", "bundle_test.max_strain=0.03", "--set", "output.vtk=false",
                                            "--resume"};
  EXPECT_EQ(wait_process(start_process(changed, out + ".changed.log"), 60).exit_code, 2);
  EXPECT_NE(read_text(out + ".changed.log").find("another scene"), std::string::npos)
      << read_text(out + ".changed.log");
  // --clean runs it again with the new value.
  std::vector<std::string> clean = changed;
  clean.back() = "--clean";
  ASSERT_EQ(wait_process(start_process(clean, out + ".clean.log"), 300).exit_code, 0) << read_text(out + ".clean.log");
  EXPECT_NE(read_text(out + "/seed=3/scene.resolved.toml").find("max_strain = 0.03"), std::string::npos);
}

}  // namespace
}  // namespace tangle
