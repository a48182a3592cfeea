// What the role commands (`dtd3 replay | learner | actor`, and the lean
// `dtd3-actor` executable) share: their options, the configuration with
// --run-dir applied, the /metrics server, thread settings and exit status.
#ifndef DTD3_APP_ROLE_COMMON_H_
#define DTD3_APP_ROLE_COMMON_H_

#include <spdlog/spdlog.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "common/metrics/exposition.h"
#include "common/metrics/metrics_server.h"
#include "common/nn/policy.h"
#include "common/util/blas_core.h"
#include "common/util/shutdown.h"
#include "idl/config.pb.h"

namespace dtd3::app {

struct RoleArgs {
  ConfigOptions config;
  std::string run_dir;  // overrides run.run_dir
  int id = 0;
  int64_t max_env_steps = 0;
  int metrics_port = 0;  // 0 = off
  std::string metrics_address = "0.0.0.0";
};

config::Config LoadRoleConfig(const RoleArgs& args);

// --config, --set, --run-dir, --metrics-port, --metrics-address.
void AddRoleOptions(CLI::App* app, RoleArgs* args);

// The role's /metrics, or null when --metrics-port is 0. Started before the
// role's DDS endpoints so a taken port fails at once (BadInput: exit 2).
// Declared after `registry` by the caller, so it stops before it.
std::unique_ptr<metrics::MetricsServer> StartMetrics(const RoleArgs& args, const metrics::Registry* registry);

// Threads on purpose: one intra-op thread per role unless configured (two
// cores shared by every process of a local cluster). Inline so that the
// call to nn::SetTorchThreads is the caller's: the LibTorch and the lean
// builds of policy.h each provide it.
inline void SetThreads(int n) {
  setenv("OPENBLAS_NUM_THREADS", std::to_string(n).c_str(), 0);
  nn::SetTorchThreads(n);
  spdlog::info("{} compute thread(s); BLAS kernels: {}", n, util::DescribeBlasCore());
}

// A role that stopped to be started again (util::RequestRestart) exits
// with kExitRestart, whatever its service returned.
inline int ExitStatus(int service_status) { return util::RestartRequested() ? kExitRestart : service_status; }

// How to start an actor process, for the `dtd3` at `dtd3_exe`: the lean
// dtd3-actor beside it if there is one (and `full` is false), else
// `dtd3_exe actor`. The role's options follow.
std::vector<std::string> ActorCommandLine(const std::string& dtd3_exe, bool full = false);

// The actor's options on `app` (a subcommand of dtd3, or the lean
// executable's top level) and what runs it (app/actor_command.cc).
Command AddActorOptions(CLI::App* app);

}  // namespace dtd3::app

#endif  // DTD3_APP_ROLE_COMMON_H_
