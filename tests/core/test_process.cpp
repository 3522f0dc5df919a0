// Child processes: the OpenMP threads shared among jobs that run at once (src/io/process.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "src/io/process.hpp"

namespace tangle::test {
namespace {

/// OMP_NUM_THREADS as a child process sees it (its console in a file of the running test's own).
std::string childs_thread_setting() {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string console = (std::filesystem::temp_directory_path() / ("tangle_process_" + test + ".txt")).string();
  const ProcessEnd end = wait_process(start_process({"/bin/sh", "-c", "echo \"$OMP_NUM_THREADS\""}, console), 30);
  EXPECT_EQ(end.exit_code, 0);
  std::ifstream in(console);
  std::string line;
  std::getline(in, line);
  return line;
}

TEST(ShareThreadsAmong, SharesTheCoresOutAndSetsThemForTheChildren) {
  unsetenv("OMP_NUM_THREADS");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = share_threads_among(2);
  EXPECT_EQ(threads, std::max(1, cores / 2));
  EXPECT_EQ(childs_thread_setting(), std::to_string(threads));
  unsetenv("OMP_NUM_THREADS");
  EXPECT_EQ(share_threads_among(4 * cores), 1);  // more jobs than cores: one thread each
  unsetenv("OMP_NUM_THREADS");
}

TEST(ShareThreadsAmong, KeepsTheUsersSetting) {
  setenv("OMP_NUM_THREADS", "3", 1);
  EXPECT_EQ(share_threads_among(2), 3);
  EXPECT_EQ(childs_thread_setting(), "3");
  unsetenv("OMP_NUM_THREADS");
}

}  // namespace
}  // namespace tangle::test
