// The QoS of every dtd3 topic, chosen on purpose and measured (docs/QOS.md).
#ifndef DTD3_COMMON_DDS_QOS_H_
#define DTD3_COMMON_DDS_QOS_H_

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace dtd3::dds {

enum class Channel {
  // Data that must not be lost (transitions, sample requests, priorities,
  // episodes): RELIABLE, TRANSIENT_LOCAL, KEEP_ALL with bounded
  // depth, so a full writer blocks (backpressure) instead of dropping, and
  // nothing written during a half-finished discovery is lost.
  kStream,
  // Answers to requests (sample batches), bounded by the requester's own
  // flow control (its requests in flight): RELIABLE, TRANSIENT_LOCAL,
  // KEEP_LAST `depth`. A requester killed with answers unacknowledged must
  // not block the writer until its lease ends (measured with KEEP_ALL 16: a
  // SIGKILLed learner's dead reader filled the history and the restarted
  // learner's requests went unanswered for 30 s, docs/QOS.md).
  kReply,
  // Only the newest sample matters and late joiners need it at once
  // (weights, credits): RELIABLE, TRANSIENT_LOCAL, writer KEEP_LAST 1,
  // reader KEEP_LAST `depth` (the topic table's: room for other writers'
  // samples beside the genuine one's, qos.cc).
  kLatest,
  // Periodic status, every message of which `dtd3 launch` records in
  // metrics.jsonl: RELIABLE, TRANSIENT_LOCAL; writer KEEP_LAST 8 (what a
  // reader that matched late still gets), reader KEEP_LAST 1024 (room for
  // every process's statuses between two takes).
  kStatus,
};

// `depth` bounds the writer's queue of unacknowledged samples (kStream) or
// its history (kReply: keep it at least the most answers a live reader can
// have outstanding);
// for a reader it is the initial allocation (its ceiling is much higher,
// see qos.cc).
eprosima::fastdds::dds::DataWriterQos WriterQos(Channel channel, int depth = 32);
eprosima::fastdds::dds::DataReaderQos ReaderQos(Channel channel, int depth = 32);

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_QOS_H_
