// Typed DDS endpoints over a DdsContext: a writer that honours backpressure
// and a reader that takes in the caller's thread (no listener callbacks, so
// no state is written from Fast DDS's threads).
//
// Include only from service .cc files: it pulls in Fast DDS headers.
#ifndef DTD3_COMMON_DDS_ENDPOINTS_H_
#define DTD3_COMMON_DDS_ENDPOINTS_H_

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>

#include "common/dds/checked_type.h"
#include "common/dds/dds_context.h"
#include "common/dds/qos.h"
#include "common/dds/topics.h"
#include "common/util/shutdown.h"
#include "common/util/status.h"
#include "common/util/stop_token.h"

namespace dtd3::dds {

// Writes samples of T. Write() blocks while the readers' queues are full
// (RELIABLE + KEEP_ALL backpressure) up to `timeout`, and retries the
// Fast DDS 2.9 spurious `false` (sample never queued; docs/QOS.md).
// Thread-compatible: one thread writes.
template <typename T, typename PubSubType>
class TypedWriter {
 public:
  // On a topic of the table (common/dds/topics.h), with its writer depth
  // or `depth`. A blocked Write() gives up when `stop` is requested (the
  // owning service's token; the default is the process-wide flag only).
  explicit TypedWriter(DdsContext* ctx, const Topic<T, PubSubType>& topic, util::StopToken stop = {})
      : TypedWriter(ctx, topic, topic.info.writer_depth, std::move(stop)) {}
  TypedWriter(DdsContext* ctx, const Topic<T, PubSubType>& topic, int depth, util::StopToken stop = {})
      : ctx_(ctx), stop_(std::move(stop)), name_(topic.info.name) {
    namespace fdds = eprosima::fastdds::dds;
    fdds::Topic* t = ctx->GetTopic(name_, fdds::TypeSupport(new CheckedPubSubType<PubSubType>()));
    writer_ = ctx->publisher()->create_datawriter(t, WriterQos(topic.info.channel, depth));
    if (writer_ == nullptr) throw std::runtime_error("cannot create DDS writer on " + name_);
  }
  ~TypedWriter() { ctx_->publisher()->delete_datawriter(writer_); }
  TypedWriter(const TypedWriter&) = delete;
  TypedWriter& operator=(const TypedWriter&) = delete;

  // OK once queued; DEADLINE_EXCEEDED if it could not be queued within
  // `timeout` (the readers' queues stayed full), CANCELLED if the writer's
  // stop token (or the process) is stopping. The caller counts a failure;
  // nothing is dropped silently. Each attempt blocks at most the QoS
  // max_blocking_time.
  [[nodiscard]] util::Status Write(T& sample, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    // Under backpressure 2.9's write() often returns false at once instead
    // of blocking; back off exponentially so a waiting writer costs no CPU.
    auto backoff = std::chrono::microseconds(50);
    while (true) {
      if (writer_->write(&sample)) return util::Status::Ok();  // bool in Fast DDS 2.9, not a ReturnCode_t
      retries_.fetch_add(1, std::memory_order_relaxed);
      if (stop_.StopRequested()) return util::Status::Cancelled("DDS write on " + name_ + ": stopping");
      if (std::chrono::steady_clock::now() >= deadline) {
        return util::Status::DeadlineExceeded("DDS write on " + name_ + ": not queued within " +
                                              std::to_string(timeout.count()) +
                                              " ms (the readers' queues stayed full)");
      }
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::microseconds(5000));
    }
  }

  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }
  // Waits until at least `n` readers are matched: DEADLINE_EXCEEDED
  // (saying how many matched) on timeout.
  [[nodiscard]] util::Status WaitForMatch(int n, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (matched() < n) {
      if (std::chrono::steady_clock::now() >= deadline) {
        return util::Status::DeadlineExceeded("DDS writer on " + name_ + ": " + std::to_string(matched()) + " of " +
                                              std::to_string(n) + " readers matched within " +
                                              std::to_string(timeout.count()) + " ms");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return util::Status::Ok();
  }
  uint64_t retries() const { return retries_.load(std::memory_order_relaxed); }

  // Blocks until every matched reader acknowledged everything written:
  // DEADLINE_EXCEEDED after `timeout`. Call before exiting so reliable data
  // is not cut off.
  util::Status WaitForAcks(std::chrono::milliseconds timeout) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    if (writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                                                                         static_cast<uint32_t>(ns % 1000000000))) ==
        ReturnCode_t::RETCODE_OK) {
      return util::Status::Ok();
    }
    return util::Status::DeadlineExceeded("DDS writer on " + name_ + ": not every sample acknowledged within " +
                                          std::to_string(timeout.count()) + " ms");
  }

 private:
  DdsContext* ctx_;
  const util::StopToken stop_;
  const std::string name_;  // the topic's, for messages
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<uint64_t> retries_{0};
};

// The identity of the DDS writer behind a sample: a hash of its GUID, never
// 0 (0 means unknown to replay::SequenceTracker). What a message claims
// (actor id, incarnation) is only a label; this says who really sent it,
// up to what an unauthenticated participant can spoof (docs/SECURITY.md).
// When a sample reached the reader, wall-clock nanoseconds (DDS's
// reception timestamp; the time of the call if the stack left it unset).
inline std::chrono::nanoseconds ReceptionTime(const eprosima::fastdds::dds::SampleInfo& info) {
  const int64_t ns = info.reception_timestamp.to_ns();
  if (ns > 0) return std::chrono::nanoseconds(ns);
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch());
}

inline uint64_t WriterKey(const eprosima::fastrtps::rtps::GUID_t& guid) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a over the 16 GUID bytes
  for (auto b : guid.guidPrefix.value) h = (h ^ b) * 1099511628211ull;
  for (auto b : guid.entityId.value) h = (h ^ b) * 1099511628211ull;
  return h == 0 ? 1 : h;
}

// Takes samples of T in the calling thread. Thread-compatible.
template <typename T, typename PubSubType>
class TypedReader {
 public:
  // On a topic of the table (common/dds/topics.h), with its reader depth
  // or `depth`.
  TypedReader(DdsContext* ctx, const Topic<T, PubSubType>& topic) : TypedReader(ctx, topic, topic.info.reader_depth) {}
  TypedReader(DdsContext* ctx, const Topic<T, PubSubType>& topic, int depth) : ctx_(ctx) {
    namespace fdds = eprosima::fastdds::dds;
    const std::string name(topic.info.name);
    fdds::Topic* t = ctx->GetTopic(name, fdds::TypeSupport(new CheckedPubSubType<PubSubType>()));
    reader_ = ctx->subscriber()->create_datareader(t, ReaderQos(topic.info.channel, depth));
    if (reader_ == nullptr) throw std::runtime_error("cannot create DDS reader on " + name);
  }
  ~TypedReader() { ctx_->subscriber()->delete_datareader(reader_); }
  TypedReader(const TypedReader&) = delete;
  TypedReader& operator=(const TypedReader&) = delete;

  // Waits up to `timeout` for data, then hands every available valid sample
  // to fn(T&), to fn(T&, uint64_t writer) with the WriterKey of the DDS
  // writer that sent it, or to fn(T&, uint64_t writer, nanoseconds
  // received) with also the wall-clock time it reached this reader (the
  // sample object is reused between calls).
  // Returns the number handed over.
  template <typename Fn>
  int Take(Fn&& fn, std::chrono::milliseconds timeout, int max_samples = 1 << 30) {
    // Wait only for a positive timeout: with 0 just take what is there
    // (wait_for_unread_message(0) is not a reliable "anything unread?").
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    if (ns > 0) {
      eprosima::fastrtps::Duration_t wait(static_cast<int32_t>(ns / 1000000000),
                                          static_cast<uint32_t>(ns % 1000000000));
      if (!reader_->wait_for_unread_message(wait)) return 0;
    }
    int n = 0;
    eprosima::fastdds::dds::SampleInfo info;
    while (n < max_samples && reader_->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++n;
      if constexpr (std::is_invocable_v<Fn, T&, uint64_t, std::chrono::nanoseconds>) {
        fn(sample_, WriterKey(info.sample_identity.writer_guid()), ReceptionTime(info));
      } else if constexpr (std::is_invocable_v<Fn, T&, uint64_t>) {
        fn(sample_, WriterKey(info.sample_identity.writer_guid()));
      } else {
        fn(sample_);
      }
    }
    return n;
  }

  // Samples received and not yet taken (the reader's queue).
  uint64_t unread() const { return reader_->get_unread_count(); }

  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }

 private:
  DdsContext* ctx_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  T sample_;
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_ENDPOINTS_H_
