#include "common/dds/qos.h"

namespace dtd3::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {
constexpr int32_t kReaderStreamCeiling = 1 << 16;
constexpr int32_t kStatusWriterDepth = 8;
constexpr int32_t kStatusReaderDepth = 1024;
}  // namespace

fdds::DataWriterQos WriterQos(Channel channel, int depth) {
  // Start from the default and only then set fields (never re-fetch the
  // default afterwards: that would overwrite what was set).
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  // Data-sharing off (docs/QOS.md, "Data-sharing"): by default Fast DDS
  // shares the samples of a plain type (SampleRequest, InsertCredit) between
  // processes of one host through a shared-memory pool guarded by an
  // interprocess mutex, whatever the transport; a process SIGKILLed while
  // holding it made its peer's reader throw and terminate (seen: a replay
  // server after its learner was killed, over UDP).
  qos.data_sharing().off();
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  // Short enough that a stopping process is never stuck in write() for
  // long; TypedWriter::Write retries up to its own timeout.
  qos.reliability().max_blocking_time = {0, 500 * 1000 * 1000};
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // Default acknowledgement timers cap throughput (docs/QOS.md).
  qos.reliable_writer_qos().times.heartbeatPeriod = {0, 100 * 1000 * 1000};
  qos.reliable_writer_qos().times.nackResponseDelay = {0, 0};
  switch (channel) {
    case Channel::kStream:
      // TRANSIENT_LOCAL, not VOLATILE: discovery can match the writer to a
      // reader before the reader matches the writer, and a VOLATILE reader
      // then never gets what was written in between (measured: the first
      // sample requests vanished). Durable writers hand those over once the
      // reader side matches; KEEP_ALL still bounds the queue at `depth`.
      qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
      qos.resource_limits().max_samples = depth;
      qos.resource_limits().max_samples_per_instance = depth;
      qos.resource_limits().max_instances = 1;
      break;
    case Channel::kReply:
      // KEEP_LAST never waits for acknowledgements to make room: a dead
      // reader (matched until its lease ends) cannot block write(). The
      // answers a live reader still needs are the newest `depth` ones as
      // long as `depth` is at least its requests in flight. TRANSIENT_LOCAL
      // for the reason streams are.
      qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = depth;
      break;
    case Channel::kLatest:
      qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = 1;
      break;
    case Channel::kStatus:
      // TRANSIENT_LOCAL for the reason streams are (a writer can match a
      // reader before the reader matches it; a VOLATILE reader then misses
      // what was written in between: the launch's first statuses). The last
      // 8 are kept for a reader that matches late.
      qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = kStatusWriterDepth;
      break;
  }
  return qos;
}

fdds::DataReaderQos ReaderQos(Channel channel, int depth) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.data_sharing().off();  // as for writers
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.reliable_reader_qos().times.heartbeatResponseDelay = {0, 0};
  switch (channel) {
    case Channel::kStream:
    case Channel::kReply:  // a reply reader is a stream reader
      // The bound lives on the writers (each keeps at most its depth
      // unacknowledged), not here: a reader with a small KEEP_ALL limit
      // shared by several writers can fill up with samples it cannot yet
      // deliver (waiting for a gap from another writer) and then never
      // accept the missing one: measured as a frozen episodes stream with
      // 4 actors. The reader's ceiling is therefore far above the sum of
      // the writers' depths; memory grows only as samples arrive.
      qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
      qos.resource_limits().max_samples = kReaderStreamCeiling;
      qos.resource_limits().max_samples_per_instance = kReaderStreamCeiling;
      qos.resource_limits().max_instances = 1;
      qos.resource_limits().allocated_samples = depth;
      break;
    case Channel::kLatest:
      // The topics have no key: every writer's samples share the reader's
      // `depth` slots. At 1, a second writer publishing faster than the
      // genuine one pushed the genuine samples out before a slow reader
      // took them, so the reader only ever saw the other writer's, and its
      // source pin (source_pin.h) took the genuine one for silent (seen as
      // an actor held back by forged credits under load).
      qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = depth > 0 ? depth : 1;
      break;
    case Channel::kStatus:
      // The topic has no key: every process's statuses share one instance,
      // so KEEP_LAST 8 here lost some whenever the reader paused (the launch
      // while it stopped the roles). 1024 is minutes of statuses of a
      // 256-actor cluster; memory grows only as they arrive.
      qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = kStatusReaderDepth;
      break;
  }
  return qos;
}

}  // namespace dtd3::dds
