#pragma once
// A stop asked for from outside (SIGINT, SIGTERM): the handler only records it; a long run
// polls stop_requested() between its steps, writes a checkpoint, flushes its series and exits
// with kExitInterrupted, saying how to resume.
namespace tangle {

/// Exit code of a run stopped by a signal after writing its checkpoint.
constexpr int kExitInterrupted = 3;

/// Installs the handlers of SIGINT and SIGTERM (idempotent).
void catch_stop_signals();
/// Whether a stop signal has arrived since the handlers were installed.
bool stop_requested();
/// The signal that asked for the stop (0 when none).
int stop_signal();
/// Asks for a stop from within the program (tests).
void request_stop(int signal);

}  // namespace tangle
