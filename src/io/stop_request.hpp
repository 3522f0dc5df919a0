#pragma once
// A stop asked for from outside (SIGINT, SIGTERM) while a run that can checkpoint is going:
// the handler only records it; the run polls stop_requested() between its steps, writes a
// checkpoint, flushes its series and exits with kExitInterrupted, saying how to resume.
// Outside such a run the signals keep their default action, and a second signal during one
// ends the process at once, so a run that stops polling can always be interrupted.
#include <stdexcept>
#include <string>

namespace tangle {

/// Exit code of a run stopped by a signal after writing its checkpoint.
constexpr int kExitInterrupted = 3;

/// Catches SIGINT and SIGTERM while alive; restores the previous handlers when destroyed.
class StopSignalScope {
 public:
  StopSignalScope();
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;

 private:
  void (*previous_interrupt_)(int);
  void (*previous_terminate_)(int);
};

/// Whether a stop signal has arrived while a StopSignalScope was alive.
bool stop_requested();
/// The signal that asked for the stop (0 when none).
int stop_signal();
/// Asks for a stop from within the program (tests).
void request_stop(int signal);

/// Thrown where a long computation polls for a stop and cannot return to its run's loop (a
/// quasi-static relaxation): the run catches it, keeps what it wrote and exits with
/// kExitInterrupted. what() says where it stopped.
class StopRequested : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws StopRequested naming `where` when a stop has been asked for.
void throw_if_stop_requested(const std::string& where);

}  // namespace tangle
