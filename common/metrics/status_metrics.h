// StatusMetrics: a role's status JSON (the flat object each role publishes
// on <ns>/status, see the service headers) mapped onto a metrics Registry,
// so the numbers a user reads on /metrics are the ones `dtd3 monitor` and
// metrics.jsonl show, computed once.
//
// Names are dtd3_<role>_<name>. Fields a table in status_metrics.cc knows
// get their type and help (counters end in _total: "inserts" is
// dtd3_replay_inserted_total); a nested object of numbers it knows becomes
// one labelled family ("rejected_by_reason": {"size": 3} is
// dtd3_replay_rejected_total{reason="size"}). Any other top-level number
// is exported as a gauge named after its key (a learner's agent metrics);
// other nested objects, strings and nulls are skipped.
//
// Thread-compatible (Update from the thread that publishes the status);
// the registry itself is thread-safe, so a MetricsServer may Render it
// meanwhile.
#ifndef DTD3_COMMON_METRICS_STATUS_METRICS_H_
#define DTD3_COMMON_METRICS_STATUS_METRICS_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/metrics/exposition.h"

namespace dtd3::metrics {

// One number of a flat JSON object: `key`, or `key`.`subkey` for a number
// inside a nested object.
struct JsonNumberField {
  std::string key;
  std::string subkey;  // "" at the top level
  double value = 0;
};

// Parses an object of numbers, strings, true/false/null and objects of
// those (one level deep). Returns false, leaving `out` unspecified, on
// anything else or malformed text.
bool ParseFlatJsonNumbers(std::string_view json, std::vector<JsonNumberField>* out);

class StatusMetrics {
 public:
  // `registry` must outlive this object. `role`: actor | replay | learner.
  StatusMetrics(Registry* registry, std::string role, int id, const std::string& host, uint64_t incarnation);

  // Sets every series from one status. Returns false (registry unchanged)
  // if `json` is not a flat object.
  bool Update(std::string_view json);

 private:
  Registry* const registry_;
  const std::string role_;
};

}  // namespace dtd3::metrics

#endif  // DTD3_COMMON_METRICS_STATUS_METRICS_H_
