// fuzz_status: one Status payload through what `dtd3 launch` and
// `dtd3 monitor` do with it (launch_command.cc, monitor_command.cc): CDR
// decode, dds::StatusIsOurs / KnownStatusRole, the metrics.jsonl line
// (dds::StatusMetricsLine, with the sanitised host), util::JsonNumber on
// the counters, and the monitor's MonitorTable with its --json snapshot.
// Contracts: a metrics.jsonl line is exactly one line; the monitor's JSON
// snapshot is one line too.
#include <chrono>
#include <string>

#include "app/monitor_table.h"
#include "common/dds/wire_checks.h"
#include "common/util/json_fields.h"
#include "idl/dds/wirePubSubTypes.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wire::Status s;
  if (!fuzz::DecodeCdr<wire::StatusPubSubType>(data, size, &s)) return 0;
  if (dds::StatusIsOurs(s)) {
    const std::string host = dds::SanitizeHost(s.host());
    const std::string l = dds::StatusMetricsLine(s);
    DTD3_FUZZ_ASSERT(l.find('\n') == l.size() - 1);
    DTD3_FUZZ_ASSERT(host.find('"') == std::string::npos);
    DTD3_FUZZ_ASSERT(l.find("\"host\":\"" + host + "\"") != std::string::npos);
    (void)util::JsonNumber(s.json(), "env_steps");
    (void)util::JsonNumber(s.json(), "updates");
  }
  if (!dds::KnownStatusRole(s.role())) return 0;
  app::MonitorTable table(5.0, 3);
  const auto now = app::MonitorTable::Clock::now();
  table.OnStatus({s.role(), s.id(), s.host(), s.pid(), s.incarnation(), s.seq_no(), s.json()}, now);
  // A learner and an actor heard too, so the policy-lag arithmetic runs on
  // the fuzzed numbers from either side.
  table.OnStatus({"learner", 0, "h", 1, 1, 1, "{\"weights_incarnation\":1,\"weights_version\":9}"}, now);
  table.OnStatus({"actor", 7, "h", 2, 2, 1, "{\"policy_incarnation\":1,\"policy_version\":3}"}, now);
  const std::string json = table.ToJson(now);
  DTD3_FUZZ_ASSERT(json.find('\n') == std::string::npos);
  (void)table.Rows(now);
  return 0;
}
