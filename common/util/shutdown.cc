#include "common/util/shutdown.h"

#include <atomic>
#include <csignal>

namespace dtd3::util {
namespace {

// Written by the signal handler and by other threads (RequestStop, the DDS
// port watchdog): a lock-free atomic is safe in both (a volatile
// sig_atomic_t is not, between threads).
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free);
std::atomic<bool> g_restart{false};

extern "C" void OnStopSignal(int) { g_stop.store(1); }

}  // namespace

void InstallStopSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool StopRequested() { return g_stop.load() != 0; }
void RequestStop() { g_stop.store(1); }
void RequestRestart() {
  g_restart.store(true);
  g_stop.store(1);
}
bool RestartRequested() { return g_restart.load(); }

}  // namespace dtd3::util
