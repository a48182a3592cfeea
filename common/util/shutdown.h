// Cooperative shutdown: SIGINT/SIGTERM only set a flag (a signal handler
// does nothing else); every role's loop polls StopRequested().
#ifndef DTD3_COMMON_UTIL_SHUTDOWN_H_
#define DTD3_COMMON_UTIL_SHUTDOWN_H_

namespace dtd3::util {

void InstallStopSignalHandlers();
bool StopRequested();
void RequestStop();  // for in-process stops (budgets, fatal errors)

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_SHUTDOWN_H_
