#include "common/util/shutdown.h"

#include <atomic>
#include <csignal>

namespace dtd3::util {
namespace {

volatile std::sig_atomic_t g_stop = 0;
std::atomic<bool> g_restart{false};

extern "C" void OnStopSignal(int) { g_stop = 1; }

}  // namespace

void InstallStopSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool StopRequested() { return g_stop != 0; }
void RequestStop() { g_stop = 1; }
void RequestRestart() {
  g_restart.store(true);
  g_stop = 1;
}
bool RestartRequested() { return g_restart.load(); }

}  // namespace dtd3::util
