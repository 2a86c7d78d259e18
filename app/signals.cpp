#include "app/signals.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>

#include <tessera/image_output.h>

namespace tessera::cli {
namespace {

CancelFlag g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<bool> g_immediate{false};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void onStopSignal(int sig) {
  int expected = 0;
  if (g_signal.compare_exchange_strong(expected, sig) && !g_immediate.load()) {
    g_stop.store(true);
    return;
  }
  // A second signal: no more waiting for the render.
  removeTemporaryOutputFiles();
  _exit(128 + g_signal.load());
}

}  // namespace

void installStopSignals(bool immediate) {
  g_immediate.store(immediate);
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

const CancelFlag& stopFlag() { return g_stop; }

int stopSignal() { return g_signal.load(); }

int stopExitCode() { return 128 + stopSignal(); }

}  // namespace tessera::cli
