#include "src/io/stop_request.hpp"

#include <csignal>

namespace tangle {
namespace {
volatile std::sig_atomic_t g_signal = 0;

/// Records the first signal; a second one takes the default action (the process ends).
extern "C" void on_stop_signal(int signal) {
  if (g_signal != 0) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_signal = signal;
}
}  // namespace

StopSignalScope::StopSignalScope()
    : previous_interrupt_(std::signal(SIGINT, on_stop_signal)),
      previous_terminate_(std::signal(SIGTERM, on_stop_signal)) {}

StopSignalScope::~StopSignalScope() {
  std::signal(SIGINT, previous_interrupt_ == SIG_ERR ? SIG_DFL : previous_interrupt_);
  std::signal(SIGTERM, previous_terminate_ == SIG_ERR ? SIG_DFL : previous_terminate_);
}

bool stop_requested() { return g_signal != 0; }
int stop_signal() { return g_signal; }
void request_stop(int signal) { g_signal = signal; }

void throw_if_stop_requested(const std::string& where) {
  if (g_signal != 0) throw StopRequested("stopped by signal " + std::to_string(g_signal) + " " + where);
}

}  // namespace tangle
