#pragma once
// Child processes of the tangle binary (sweeps, validation studies): each runs with its
// console (stdout and stderr) redirected to a file.
#include <string>
#include <vector>

#include <sys/types.h>

namespace tangle {

/// The process group of a child: the caller's, so that a Ctrl-C at the terminal reaches it
/// too, or its own, so that only the caller decides which signal it gets.
enum class ProcessGroup { Parent, Own };

/// Starts argv[0] with the arguments argv[1..], its console written to console_path.
/// Throws InvariantError when no process can be started.
pid_t start_process(const std::vector<std::string>& argv, const std::string& console_path,
                    ProcessGroup group = ProcessGroup::Parent);

/// OpenMP threads for each of `jobs` children running at once: OMP_NUM_THREADS if it is set,
/// else the cores shared out (at least 1), which it then sets for the children to inherit.
/// Without it each child would take every core, and their threads, spinning at barriers,
/// would slow each other down.
int share_threads_among(int jobs);

/// The end of a child process.
struct ProcessEnd {
  int exit_code = -1;      ///< the exit status, or 128 + the signal that ended it
  bool timed_out = false;  ///< killed when the time limit ran out
  double wall_seconds = 0; ///< from the start (or the call of wait_process) to the end [s]
};

/// The exit code of a child ended by a signal (128 + signal), as shells report it.
int exit_code_of(int wait_status);

/// A child being waited for.
struct RunningProcess {
  pid_t pid = -1;
  double start = 0;  ///< wall_seconds() when it was started
};

/// Without blocking: true, with `end` filled, when the child has ended, or once time_limit_s
/// has passed since its start (<= 0: no limit), when it is killed (SIGKILL).
bool poll_process(const RunningProcess& child, double time_limit_s, ProcessEnd& end);

/// Waits for the child, killing it as poll_process does.
ProcessEnd wait_process(pid_t pid, double time_limit_s);

}  // namespace tangle
