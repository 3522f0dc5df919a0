#include "src/io/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "src/core/errors.hpp"
#include "src/io/run_log.hpp"

namespace tangle {

pid_t start_process(const std::vector<std::string>& args, const std::string& console_path, ProcessGroup group) {
  TANGLE_CHECK(!args.empty(), "a process needs an executable");
  std::vector<std::string> owned = args;
  std::vector<char*> argv;
  for (std::string& a : owned) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw InvariantError("cannot start the process " + args[0]);
  if (pid == 0) {
    if (group == ProcessGroup::Own) setpgid(0, 0);
    const int fd = open(console_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  if (group == ProcessGroup::Own) setpgid(pid, pid);  // also here: a signal sent at once finds the group
  return pid;
}

int share_threads_among(int jobs) {
  TANGLE_CHECK(jobs >= 1, "at least one job");
  if (const char* set = std::getenv("OMP_NUM_THREADS"); set && *set) return std::max(1, std::atoi(set));
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::max(1, cores / jobs);
  setenv("OMP_NUM_THREADS", std::to_string(threads).c_str(), 1);
  return threads;
}

int exit_code_of(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

bool poll_process(const RunningProcess& child, double time_limit_s, ProcessEnd& end) {
  int status = 0;
  const pid_t done = waitpid(child.pid, &status, WNOHANG);
  if (done < 0) throw InvariantError("lost track of the child process " + std::to_string(child.pid));
  if (done == 0) {
    if (!(time_limit_s > 0) || wall_seconds() - child.start <= time_limit_s) return false;
    kill(child.pid, SIGKILL);
    waitpid(child.pid, &status, 0);
    end.timed_out = true;
  }
  end.exit_code = exit_code_of(status);
  end.wall_seconds = wall_seconds() - child.start;
  return true;
}

ProcessEnd wait_process(pid_t pid, double time_limit_s) {
  const RunningProcess child{pid, wall_seconds()};
  ProcessEnd end;
  while (!poll_process(child, time_limit_s, end)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return end;
}

}  // namespace tangle
