// The run log and its progress lines: what reaches the file, and how the ETA is labelled.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

#include "src/io/run_log.hpp"
#include "tests/file_text.hpp"

namespace tangle {
namespace {

using test::read_text;

// Progress printed at every update (interval 0) reaches the file only at the first update, at
// the record interval and at the end of the work; a cap the run may stop short of is shown as an
// upper bound of the time left.
TEST(RunLog, ProgressReachesTheFileAtItsIntervalAndAnUpperBoundIsLabelled) {
  const std::string path = (std::filesystem::temp_directory_path() / "tangle_run_log_progress.log").string();
  {
    RunLog log(path, false);
    log.info("start");
    Progress expected(log, "steps", 10, 0.0, Progress::Total::Expected, 3600.0);
    for (int k = 0; k <= 10; ++k) expected.update(k);
    Progress capped(log, "pull", 10, 0.0, Progress::Total::UpperBound, 0.0);
    capped.update(5, "F = 1 N");
  }
  const std::string text = read_text(path);
  std::istringstream lines(text);
  int steps_lines = 0, pull_lines = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("steps: ", 0) == 0) {
      ++steps_lines;
      EXPECT_EQ(line.find("ETA <="), std::string::npos) << line;
    }
    if (line.rfind("pull: ", 0) == 0) {
      ++pull_lines;
      EXPECT_NE(line.find(" 50.0%"), std::string::npos) << line;
      EXPECT_NE(line.find("ETA <= "), std::string::npos) << line;
      EXPECT_NE(line.find("F = 1 N"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(steps_lines, 2) << "the first update and the last:\n" << text;
  EXPECT_NE(text.find("steps: 100.0%"), std::string::npos) << text;
  EXPECT_EQ(pull_lines, 1) << text;
  std::filesystem::remove(path);
}

// A run resumed half-way estimates the time left from the work done since it resumed: a
// tenth of the total in the elapsed time leaves four times as long for the remaining 40 %.
TEST(RunLog, ProgressOfAResumedRunRatesOnlyTheWorkSinceItResumed) {
  const std::string path = (std::filesystem::temp_directory_path() / "tangle_run_log_resumed.log").string();
  {
    RunLog log(path, false);
    Progress resumed(log, "pull", 100, 0.0, Progress::Total::Expected, 0.0);
    resumed.update(50);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    resumed.update(60);
  }
  std::istringstream lines(read_text(path));
  std::string last;
  for (std::string line; std::getline(lines, line);) last = line;
  double elapsed = 0, eta = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "pull: %*f%%  elapsed %lfs  ETA %lfs", &elapsed, &eta), 2) << last;
  ASSERT_GT(elapsed, 0.5) << last;
  EXPECT_NEAR(eta / elapsed, 4.0, 0.6) << last;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace tangle
