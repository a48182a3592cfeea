// Cooperative shutdown: SIGINT/SIGTERM only set a flag (a signal handler
// does nothing else); every role's loop polls StopRequested().
#ifndef DTD3_COMMON_UTIL_SHUTDOWN_H_
#define DTD3_COMMON_UTIL_SHUTDOWN_H_

namespace dtd3::util {

void InstallStopSignalHandlers();
bool StopRequested();
void RequestStop();  // for in-process stops (budgets, fatal errors)
// A stop after which the process wants to be started again (its role
// command exits with app::kExitRestart, which dtd3 launch restarts).
void RequestRestart();
bool RestartRequested();

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_SHUTDOWN_H_
