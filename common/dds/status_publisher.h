// StatusPublisher: a role's periodic status on <ns>/status (role, id, the
// process identity host/pid/incarnation, sequence number, wall time,
// counters as one flat JSON object), read by `dtd3 launch`, the tests and
// any monitor; and, given a metrics registry, the same numbers on the
// role's /metrics (common/metrics/status_metrics.h). Thread-compatible.
// Include only from service .cc files (Fast DDS headers).
#ifndef DTD3_COMMON_DDS_STATUS_PUBLISHER_H_
#define DTD3_COMMON_DDS_STATUS_PUBLISHER_H_

#include <chrono>
#include <memory>
#include <string>

#include "common/dds/endpoints.h"
#include "common/metrics/status_metrics.h"
#include "common/util/clock.h"
#include "common/util/process_identity.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::dds {

class StatusPublisher {
 public:
  // `incarnation`: the role's own per-process-start number (wire.idl).
  // `registry` (may be null, else must outlive this): updated from every
  // status published.
  StatusPublisher(DdsContext* ctx, std::string role, int id, uint64_t incarnation,
                  metrics::Registry* registry = nullptr)
      : writer_(ctx, topics::kStatus),
        role_(std::move(role)),
        id_(static_cast<uint32_t>(id)),
        incarnation_(incarnation) {
    if (registry != nullptr) {
      metrics_ = std::make_unique<metrics::StatusMetrics>(registry, role_, id, util::HostName(), incarnation);
    }
  }

  // Never blocks for long: a status is superseded by the next one.
  void Publish(const std::string& json) {
    wire::Status msg;
    msg.role(role_);
    msg.id(id_);
    msg.host(util::HostName());
    msg.pid(util::ProcessId());
    msg.incarnation(incarnation_);
    msg.seq_no(seq_no_++);
    msg.time_ns(util::WallNanos());
    msg.json(json);
    if (metrics_ != nullptr) metrics_->Update(json);
    // A status that cannot be queued is superseded by the next one; its
    // seq_no gap shows readers it was missed.
    (void)writer_.Write(msg, std::chrono::milliseconds(100));
  }
  // Before exiting: lets the final status reach its readers.
  void Flush() { writer_.WaitForAcks(std::chrono::milliseconds(500)); }

 private:
  TypedWriter<wire::Status, wire::StatusPubSubType> writer_;
  const std::string role_;
  const uint32_t id_;
  const uint64_t incarnation_;
  uint64_t seq_no_ = 0;
  std::unique_ptr<metrics::StatusMetrics> metrics_;
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_STATUS_PUBLISHER_H_
