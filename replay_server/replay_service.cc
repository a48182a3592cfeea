#include "replay_server/replay_service.h"

#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "common/config/config.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/dds/logged_source_pin.h"
#include "common/dds/status_publisher.h"
#include "common/dds/wire_checks.h"
#include "common/util/check.h"
#include "common/util/clock.h"
#include "common/util/logging.h"
#include "common/util/mutex.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"
#include "replay_server/batch_span.h"
#include "replay_server/replay_config.h"
#include "replay_server/replay_snapshots.h"
#include "replay_server/sender_registry.h"
#include "replay_server/sequence_tracker.h"
#include "replay_server/table.h"

namespace dtd3::replay {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Adds the nanoseconds since `start` to a busy-time counter read by the
// status thread.
void AddBusySince(Clock::time_point start, std::atomic<int64_t>* total) {
  total->fetch_add(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count(),
                   std::memory_order_relaxed);
}

// The answers a live learner can still need are its requests in flight:
// the reply history keeps at least that many (docs/QOS.md).
static_assert(dds::topics::kSampleBatches.info.writer_depth >= config::kMaxRequestsInFlight);

enum Reject { kLayoutHash, kDimensions, kSize, kInvalidValue, kSequence, kNumRejects };
constexpr const char* kRejectNames[kNumRejects] = {"layout_hash", "dimensions", "size", "invalid_value", "sequence"};

}  // namespace

class ReplayService::Impl {
 public:
  Impl(const config::Config& config, const dds::TransitionLayout& layout, std::unique_ptr<Table> table,
       dds::DdsContext* dds, util::StopToken stop, const ReplayServiceOptions& options, metrics::Registry* metrics)
      : config_(config),
        options_(options),
        layout_(layout),
        table_(std::move(table)),
        dds_(dds),
        stop_(std::move(stop)),
        // Shared by every actor: deep enough that writers and the ingest thread
        // overlap instead of taking turns (measured +8-57% stored/s).
        transitions_(dds_, dds::topics::kTransitions),
        requests_(dds_, dds::topics::kSampleRequests),
        priorities_(dds_, dds::topics::kPriorities),
        batches_(dds_, dds::topics::kSampleBatches, stop_),
        credits_(dds_, dds::topics::kInsertCredits, stop_),
        status_(dds_, "replay", 0, util::WallNanos(), metrics),
        snapshots_(config, layout, table_.get(), &sequences_, stop_) {
    DTD3_CHECK(table_ != nullptr);
    DTD3_CHECK(table_->shape().obs_dim == layout.obs_dim && table_->shape().act_dim == layout.action_width());
  }

  int Run() {
    spdlog::info("replay: table capacity {} sampler {} obs_dim {} on domain {} namespace '{}' profile {}",
                 table_->capacity(), ReplayConfig::Sampler_Name(SamplerOf(table_->prioritized())), layout_.obs_dim,
                 config_.transport().domain_id(), dds_->run_namespace(), dds_->profile());
    const bool snapshots = config_.replay().snapshot();
    if (snapshots) {
      if (!snapshots_.RestoreAtStart(options_.ignore_bad_snapshot)) return 2;
      // A restored tracker's senders and gaps (none when nothing was restored).
      senders_.store(sequences_.senders());
      gap_batches_.store(sequences_.gaps());
      snapshots_.Start();
    }
    std::thread ingest([this] { IngestLoop(); });
    std::thread sampler([this] { SampleLoop(); });
    const auto period = std::chrono::duration<double>(config_.run().status_period_s());
    auto next_status = Clock::now() + period;
    TableStats last = table_->Stats();
    auto last_time = Clock::now();
    while (!stop_.StopRequested()) {
      std::this_thread::sleep_for(20ms);
      PublishCredit();
      if (Clock::now() < next_status) continue;
      next_status = Clock::now() + std::chrono::duration_cast<Clock::duration>(period);  // no burst after a stall
      const TableStats now = table_->Stats();
      const double dt = std::chrono::duration<double>(Clock::now() - last_time).count();
      last_time = Clock::now();
      Report(now, (now.inserts - last.inserts) / dt, (now.samples - last.samples) / dt);
      last = now;
    }
    ingest.join();      // drains what already arrived
    snapshots_.Join();  // ends within 100 ms, or after its snapshot
    table_->Close();
    sampler.join();
    if (snapshots) snapshots_.TakeFinal();  // nothing changes the table any more
    Report(table_->Stats(), 0, 0);
    status_.Flush();
    spdlog::info("replay: stopped");
    return 0;
  }

  ReplayCounters Counters() const {
    ReplayCounters c;
    const TableStats t = table_->Stats();
    c.size = t.size;
    c.inserts = t.inserts;
    c.samples = t.samples;
    c.priority_updates = t.priority_updates;
    c.stale_priority_updates = t.stale_priority_updates;
    c.rejected_layout_hash = rejects_[kLayoutHash].load();
    c.rejected_dimensions = rejects_[kDimensions].load();
    c.rejected_size = rejects_[kSize].load();
    c.rejected_invalid_value = rejects_[kInvalidValue].load();
    c.rejected_sequence = rejects_[kSequence].load();
    c.gap_batches = gap_batches_.load();
    c.duplicate_batches = duplicate_batches_.load();
    c.conflicting_batches = conflicting_batches_.load();
    c.bad_priority_updates = bad_priority_updates_.load();
    c.bad_requests = bad_requests_.load();
    c.foreign_requests = foreign_requests_.load();
    c.foreign_priority_updates = foreign_priority_updates_.load();
    c.unsent_batches = unsent_batches_.load();
    {
      util::MutexLock lock(by_actor_mu_);
      c.senders = registry_.Live(Clock::now());
    }
    return c;
  }

 private:
  // The rate limiter's insert headroom for the actors (wire.idl InsertCredit).
  void PublishCredit() {
    const TableStats s = table_->Stats();
    credit_.layout_hash(dds::kInsertCreditVersion);
    credit_.seq_no(credit_.seq_no() + 1);
    credit_.inserts(static_cast<uint64_t>(s.inserts));
    credit_.headroom(static_cast<uint64_t>(s.insert_headroom));
    {
      // Live senders only: a killed actor's share goes back to the others.
      util::MutexLock lock(by_actor_mu_);
      senders_.store(registry_.Live(Clock::now()), std::memory_order_relaxed);
    }
    credit_.senders(static_cast<uint32_t>(senders_.load(std::memory_order_relaxed)));
    if (const util::Status st = credits_.Write(credit_, 100ms); !st.ok() && st.code() != StatusCode::kCancelled) {
      spdlog::warn("replay: insert credit not published: {}", st.message());
    }
  }

  void CountReject(Reject reason, const std::string& detail) {
    rejects_[reason].fetch_add(1, std::memory_order_relaxed);
    uint64_t suppressed = 0;
    if (reject_log_[reason].ShouldLog(&suppressed)) {
      spdlog::warn("replay: rejected a transition batch ({}): {} [{} similar suppressed]", kRejectNames[reason], detail,
                   suppressed);
    }
  }

  void IngestLoop() {
    std::vector<int32_t> actor_ids;
    std::vector<int64_t> versions;
    while (!stop_.StopRequested()) {
      transitions_.Take(
          [&](wire::TransitionBatch& m, uint64_t writer) {
            const auto t0 = Clock::now();
            Ingest(m, writer, &actor_ids, &versions);
            AddBusySince(t0, &ingest_busy_ns_);
          },
          100ms);
    }
    // Store what already arrived before stopping.
    while (transitions_.Take(
               [&](wire::TransitionBatch& m, uint64_t writer) { Ingest(m, writer, &actor_ids, &versions); }, 0ms) > 0) {
    }
  }

  // `writer`: the DDS writer the batch came from (dds::WriterKey); it, not
  // the identity the batch claims, decides whose sequence state moves.
  void Ingest(wire::TransitionBatch& m, uint64_t writer, std::vector<int32_t>* actor_ids,
              std::vector<int64_t>* versions) {
    const dds::BatchShapeCheck shape = dds::CheckTransitionBatchShape(m, layout_, table_->capacity());
    if (!shape.ok()) {
      CountReject(shape.verdict == dds::BatchShape::kLayoutHash   ? kLayoutHash
                  : shape.verdict == dds::BatchShape::kDimensions ? kDimensions
                                                                  : kSize,
                  shape.detail);
      return;
    }
    const size_t n = m.count();
    // Sequence check after the cheap shape checks but before the data is
    // trusted: an impossible number rejects the batch.
    // The sequence state moves only when the batch is stored (below).
    const auto seq = sequences_.Check(m.actor_id(), m.incarnation(), m.seq_no(), writer);
    if (seq.conflicting) {
      // Another writer owns this claimed identity: counted and labelled; its
      // batches move only a state of their own (SequenceTracker). Logged
      // once per such writer.
      conflicting_batches_.fetch_add(1, std::memory_order_relaxed);
      if (seq.first) {
        spdlog::warn(
            "replay: a second DDS writer claims actor {} incarnation {} (host '{}' pid {}, seq_no {}); "
            "its batches are kept apart from the first writer's",
            m.actor_id(), m.incarnation(), m.host(), m.pid(), m.seq_no());
      }
    }
    if (seq.verdict == SequenceTracker::Verdict::kDuplicate) {
      // Already stored (a resend after a rematch) or forged: dropped, not a reject.
      duplicate_batches_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (seq.verdict == SequenceTracker::Verdict::kImplausible) {
      CountReject(kSequence, "actor " + std::to_string(m.actor_id()) + " seq_no " + std::to_string(m.seq_no()) +
                                 " jumps more than " + std::to_string(SequenceTracker::kMaxJump) +
                                 " batches past the last one seen");
      return;
    }
    actor_ids->assign(n, static_cast<int32_t>(m.actor_id()));
    versions->assign(n, static_cast<int64_t>(m.policy_version()));
    const TransitionSpan span = SpanOfBatch(m, layout_, table_->shape(), actor_ids->data(), versions->data());
    // Inserts never wait for the rate limiter: blocking this thread would
    // fill the DDS reader and turn reliable backpressure into a resend storm
    // (measured: half a core per actor). Actors pace themselves instead
    // (actor.max_env_steps_per_s).
    // The sequence state moves under the table's lock, with the items, so
    // that a snapshot holds both or neither.
    const Status s = table_->InsertBatch(span, nullptr, 0ns, nullptr,
                                         [&] { sequences_.Commit(m.actor_id(), m.incarnation(), m.seq_no(), writer); });
    if (!s.ok()) {
      CountReject(kInvalidValue, "actor " + std::to_string(m.actor_id()) + ": " + s.message());
      return;
    }
    if (seq.verdict == SequenceTracker::Verdict::kGap && !seq.conflicting) {
      gap_batches_.fetch_add(seq.missing, std::memory_order_relaxed);
      spdlog::warn("replay: actor {} skipped {} batch(es) before seq_no {}", m.actor_id(), seq.missing, m.seq_no());
    }
    SenderRegistry::Stored stored;
    {
      util::MutexLock lock(by_actor_mu_);
      stored = registry_.OnStored(m.actor_id(), m.incarnation(), m.host(), m.pid(), n, Clock::now());
    }
    if (stored.new_sender) LogNewSender(m, stored);
  }

  // Two processes with one actor id are two senders, both counted
  // (SenderRegistry); the log says which case it looks like.
  static void LogNewSender(const wire::TransitionBatch& m, const SenderRegistry::Stored& stored) {
    if (!stored.has_other) {
      spdlog::info("replay: new sender: actor {} (host {} pid {} incarnation {})", m.actor_id(), m.host(), m.pid(),
                   m.incarnation());
    } else if (stored.other.host == m.host()) {
      spdlog::info(
          "replay: new sender: actor {} (host {} pid {} incarnation {}) while actor {} pid {} (incarnation {}) was "
          "live: a restart, or a second process with that id; counted as separate senders",
          m.actor_id(), m.host(), m.pid(), m.incarnation(), m.actor_id(), stored.other.pid, stored.other.incarnation);
    } else {
      spdlog::warn(
          "replay: actor {} on host {} (pid {} incarnation {}) while actor {} on host {} (pid {}) is live: both are "
          "counted, as separate senders; per-actor totals add them up (give each host's actors their own "
          "--actor-id to tell them apart)",
          m.actor_id(), m.host(), m.pid(), m.incarnation(), m.actor_id(), stored.other.host, stored.other.pid);
    }
  }

  void SampleLoop() {
    std::deque<wire::SampleRequest> pending;
    // Requests of a writer the pin refused, for when it takes over.
    dds::HeldSamples<wire::SampleRequest> held_requests(config::kMaxRequestsInFlight);
    wire::SampleBatch out;
    std::vector<Key> keys;
    std::vector<double> td;
    std::vector<int32_t> actor_ids;
    std::vector<int64_t> versions;
    // A request taken off the topic (or held for a learner that took over).
    auto accept = [&](const wire::SampleRequest& r) {
      if (dds::SampleRequestLayoutOk(r, layout_.Hash())) {
        pending.push_back(r);
        return;
      }
      bad_requests_.fetch_add(1, std::memory_order_relaxed);
      uint64_t suppressed = 0;
      if (request_log_.ShouldLog(&suppressed)) {
        spdlog::warn("replay: ignored sample request {} from learner {}: layout hash {} != {} [{} suppressed]",
                     r.request_id(), r.learner_id(), r.layout_hash(), layout_.Hash(), suppressed);
      }
    };
    while (!stop_.StopRequested()) {
      requests_.Take(
          [&](wire::SampleRequest& r, uint64_t writer, std::chrono::nanoseconds received) {
            switch (request_source_.Offer(writer, received)) {
              case dds::SourcePin::Verdict::kOtherWriter:
                foreign_requests_.fetch_add(1, std::memory_order_relaxed);
                held_requests.Hold(writer, r);  // a restarted learner's, if it takes over
                return;
              case dds::SourcePin::Verdict::kNewlyPinned:
                for (const wire::SampleRequest& h : held_requests.Release(writer)) accept(h);
                break;
              case dds::SourcePin::Verdict::kPinned:
                break;
            }
            accept(r);
          },
          pending.empty() ? 20ms : 0ms);
      priorities_.Take(
          [&](wire::PriorityUpdate& u, uint64_t writer, std::chrono::nanoseconds received) {
            // A refused update is dropped, not held: priorities are estimates
            // the next sample of the item refreshes.
            if (priority_source_.Offer(writer, received) == dds::SourcePin::Verdict::kOtherWriter) {
              foreign_priority_updates_.fetch_add(1, std::memory_order_relaxed);
              return;
            }
            if (!dds::PriorityUpdateShapeOk(u, layout_.Hash())) {
              bad_priority_updates_.fetch_add(1, std::memory_order_relaxed);
              return;
            }
            const auto t0 = Clock::now();
            td.assign(u.td_errors().begin(), u.td_errors().end());
            if (!table_->UpdatePriorities(u.keys().data(), td.data(), static_cast<int64_t>(td.size())).ok()) {
              bad_priority_updates_.fetch_add(1, std::memory_order_relaxed);
            }
            AddBusySince(t0, &sample_busy_ns_);
          },
          0ms);
      // A batch written before the learner's reader matched would be lost
      // (VOLATILE): wait for the match.
      if (pending.empty() || batches_.matched() == 0) continue;
      const wire::SampleRequest& r = pending.front();
      const int64_t b = r.batch_size();
      if (!dds::SampleBatchSizeOk(b)) {
        spdlog::warn("replay: sample request {} with batch_size {} ignored (must be in [1, {}])", r.request_id(), b,
                     dds::kMaxSampleBatch);
        pending.pop_front();
        continue;
      }
      const size_t n = static_cast<size_t>(b);
      const auto t0 = Clock::now();
      // The sampling thread's work on this request: sampling and sending
      // (not a wait for the rate limiter, which sets `total` to null).
      struct BusyScope {
        std::atomic<int64_t>* total;
        Clock::time_point start;
        ~BusyScope() {
          if (total != nullptr) AddBusySince(start, total);
        }
      } busy{&sample_busy_ns_, t0};
      out.layout_hash(layout_.Hash());
      out.learner_id(r.learner_id());
      out.request_id(r.request_id());
      out.obs_dim(static_cast<uint16_t>(layout_.obs_dim));
      out.act_dim(static_cast<uint16_t>(layout_.act_dim));
      out.count(static_cast<uint32_t>(n));
      out.data().resize(n * layout_.floats_per_item());
      out.flags().resize(n * dds::TransitionLayout::kFlagsPerItem);
      out.keys().resize(n);
      out.is_weights().resize(n);
      actor_ids.resize(n);
      versions.resize(n);
      SampleOutput so;
      BindBatchBlocks(&so.transitions, layout_, table_->shape(), n, out.data().data(), out.flags().data());
      so.transitions.actor_id = actor_ids.data();
      so.transitions.policy_version = versions.data();
      so.keys = out.keys().data();
      so.weights = out.is_weights().data();
      const Status s = table_->SampleBatch(b, 10ms, so);
      if (s.code() == StatusCode::kDeadlineExceeded) {  // rate limiter: retry
        busy.total = nullptr;
        continue;
      }
      if (!s.ok()) {
        if (s.code() != StatusCode::kCancelled) spdlog::warn("replay: sampling failed: {}", s.message());
        pending.pop_front();
        continue;
      }
      if (const util::Status st = batches_.Write(out, 2s); !st.ok()) {
        unsent_batches_.fetch_add(1, std::memory_order_relaxed);
        if (st.code() != StatusCode::kCancelled) {
          spdlog::warn("replay: sample batch {} not sent (learner gone?): {}", r.request_id(), st.message());
        }
      }
      pending.pop_front();
    }
  }

  void Report(const TableStats& s, double inserts_per_s, double samples_per_s) {
    uint64_t rejected = 0;
    std::string by_reason;
    for (int i = 0; i < kNumRejects; ++i) {
      const uint64_t v = rejects_[i].load();
      rejected += v;
      by_reason += std::string(i ? "," : "") + "\"" + kRejectNames[i] + "\":" + std::to_string(v);
    }
    std::string by_actor, by_sender;
    uint64_t senders_seen = 0;
    {
      util::MutexLock lock(by_actor_mu_);
      registry_.Forget(Clock::now());
      senders_seen = registry_.seen();
      for (const auto& [id, n] : registry_.inserts_by_actor()) {
        by_actor += std::string(by_actor.empty() ? "" : ",") + "\"" + std::to_string(id) + "\":" + std::to_string(n);
      }
      // "actor/host/pid/incarnation": n, for the senders remembered now.
      for (const auto& [key, sender] : registry_.senders()) {
        std::string host;
        for (char c : sender.host)
          host += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
        by_sender += std::string(by_sender.empty() ? "" : ",") + "\"" + std::to_string(sender.actor_id) + "/" + host +
                     "/" + std::to_string(sender.pid) + "/" + std::to_string(sender.incarnation) +
                     "\":" + std::to_string(sender.inserts);
      }
    }
    std::string snapshot_fields;
    snapshots_.AppendStatusJson(&snapshot_fields);
    char json[4096];
    std::snprintf(
        json, sizeof json,
        "{\"inserts_by_actor\":{%s},\"size\":%lld,\"inserts\":%lld,\"samples\":%lld,\"evictions\":%lld,"
        "\"inserts_per_s\":%.1f,"
        "\"samples_per_s\":%.1f,\"rejected\":%llu,\"rejected_by_reason\":{%s},\"gap_batches\":%llu,"
        "\"duplicate_batches\":%llu,\"conflicting_batches\":%llu,\"senders\":%llu,\"stale_priority_updates\":%lld,"
        "\"bad_priority_updates\":%llu,\"bad_requests\":%llu,\"foreign_requests\":%llu,"
        "\"foreign_priority_updates\":%llu,"
        "\"unsent_batches\":%llu,\"beta\":%.4f,\"priority_updates\":%lld,%s}",
        by_actor.c_str(), static_cast<long long>(s.size), static_cast<long long>(s.inserts),
        static_cast<long long>(s.samples), static_cast<long long>(s.evictions), inserts_per_s, samples_per_s,
        static_cast<unsigned long long>(rejected), by_reason.c_str(),
        static_cast<unsigned long long>(gap_batches_.load()),
        static_cast<unsigned long long>(duplicate_batches_.load()),
        static_cast<unsigned long long>(conflicting_batches_.load()), static_cast<unsigned long long>(senders_.load()),
        static_cast<long long>(s.stale_priority_updates), static_cast<unsigned long long>(bad_priority_updates_.load()),
        static_cast<unsigned long long>(bad_requests_.load()),
        static_cast<unsigned long long>(foreign_requests_.load()),
        static_cast<unsigned long long>(foreign_priority_updates_.load()),
        static_cast<unsigned long long>(unsent_batches_.load()), s.beta, static_cast<long long>(s.priority_updates),
        snapshot_fields.c_str());
    spdlog::info(
        "replay: size {} inserts/s {:.0f} samples/s {:.0f} inserts {} samples {} evictions {} rejected {} "
        "gaps {} duplicates {}",
        s.size, inserts_per_s, samples_per_s, s.inserts, s.samples, s.evictions, rejected, gap_batches_.load(),
        duplicate_batches_.load());
    // The ingest and sampling threads' busy fractions since the last
    // report, and the batches received but not yet stored.
    const auto now = Clock::now();
    const double window_ns = std::chrono::duration<double, std::nano>(now - last_report_).count();
    const int64_t ingest_ns = ingest_busy_ns_.load(), sample_ns = sample_busy_ns_.load();
    const double ingest_busy = window_ns > 0 ? (ingest_ns - last_ingest_ns_) / window_ns : 0;
    const double sample_busy = window_ns > 0 ? (sample_ns - last_sample_ns_) / window_ns : 0;
    last_report_ = now;
    last_ingest_ns_ = ingest_ns;
    last_sample_ns_ = sample_ns;
    const uint64_t queue = transitions_.unread();
    spdlog::info("replay: time ingest {:.0f}% sampling {:.0f}%, {} batches queued for ingest", 100 * ingest_busy,
                 100 * sample_busy, queue);
    std::string status_json(json);
    char busy[160];
    std::snprintf(busy, sizeof busy,
                  ",\"time_ingest\":%.3f,\"time_sampling\":%.3f,\"ingest_queue\":%llu,\"insert_headroom\":%lld",
                  ingest_busy, sample_busy, static_cast<unsigned long long>(queue),
                  static_cast<long long>(std::min<int64_t>(s.insert_headroom, int64_t{1} << 62)));
    status_json.insert(status_json.size() - 1, busy);
    status_json.insert(status_json.size() - 1, ",\"senders_seen\":" + std::to_string(senders_seen) +
                                                   ",\"inserts_by_sender\":{" + by_sender + "}");
    status_.Publish(status_json);
  }

  const config::Config config_;
  const ReplayServiceOptions options_;
  const dds::TransitionLayout layout_;
  const std::unique_ptr<Table> table_;
  dds::DdsContext* const dds_;  // not owned: outlives the service
  const util::StopToken stop_;
  dds::TypedReader<wire::TransitionBatch, wire::TransitionBatchPubSubType> transitions_;
  dds::TypedReader<wire::SampleRequest, wire::SampleRequestPubSubType> requests_;
  dds::TypedReader<wire::PriorityUpdate, wire::PriorityUpdatePubSubType> priorities_;
  dds::TypedWriter<wire::SampleBatch, wire::SampleBatchPubSubType> batches_;
  dds::TypedWriter<wire::InsertCredit, wire::InsertCreditPubSubType> credits_;
  wire::InsertCredit credit_;  // main thread only
  // Nanoseconds the ingest and sampling threads spent on work (status
  // time_ingest, time_sampling); the last report's values (main thread).
  std::atomic<int64_t> ingest_busy_ns_{0}, sample_busy_ns_{0};
  Clock::time_point last_report_ = Clock::now();
  int64_t last_ingest_ns_ = 0, last_sample_ns_ = 0;
  dds::StatusPublisher status_;
  // Checked and read on the ingest thread; written there under the table's
  // lock (InsertBatch's on_stored) and read under it by snapshots.
  SequenceTracker sequences_;
  // The restore at start, the periodic snapshots' thread (joined before
  // the table and the tracker go) and the final snapshot.
  ReplaySnapshots snapshots_;
  std::atomic<uint64_t> senders_{0};
  std::atomic<uint64_t> rejects_[kNumRejects] = {};
  util::RateLimitedLog reject_log_[kNumRejects];  // ingest thread only
  std::atomic<uint64_t> gap_batches_{0};
  std::atomic<uint64_t> duplicate_batches_{0};    // seq_no at or below the sender's last stored one: dropped
  std::atomic<uint64_t> conflicting_batches_{0};  // from a writer other than the one owning the claimed identity
  std::atomic<uint64_t> bad_priority_updates_{0};
  std::atomic<uint64_t> bad_requests_{0};
  std::atomic<uint64_t> foreign_requests_{0};          // from a writer other than the pinned learner's
  std::atomic<uint64_t> foreign_priority_updates_{0};  // likewise
  // The learner's writers of requests and of priority updates (SampleLoop's
  // thread only). A restarted learner's new writers take over after 0.5 s
  // of silence of the old ones; its requests refused before that are held
  // and served then (SampleLoop's held_requests).
  // One learner asks for samples and updates priorities: another writer's
  // are refused while its writers are live (dds::SourcePin).
  dds::LoggedSourcePin request_source_{"replay", "sample request", "learner", std::chrono::milliseconds(500)};
  dds::LoggedSourcePin priority_source_{"replay", "priority update", "learner", std::chrono::milliseconds(500)};
  util::RateLimitedLog request_log_;  // sampling thread only
  std::atomic<uint64_t> unsent_batches_{0};
  mutable util::Mutex by_actor_mu_;
  SenderRegistry registry_ GUARDED_BY(by_actor_mu_);
};

ReplayService::ReplayService(const config::Config& config, const dds::TransitionLayout& layout,
                             std::unique_ptr<Table> table, dds::DdsContext* dds, util::StopToken stop,
                             const ReplayServiceOptions& options, metrics::Registry* metrics)
    : impl_(std::make_unique<Impl>(config, layout, std::move(table), dds, std::move(stop), options, metrics)) {}

ReplayService::~ReplayService() = default;

int ReplayService::Run() { return impl_->Run(); }

ReplayCounters ReplayService::Counters() const { return impl_->Counters(); }

std::unique_ptr<Table> MakeReplayTable(const config::Config& config, const dds::TransitionLayout& layout) {
  // Keys start at wall-clock nanoseconds so a restarted server never
  // reissues a key a learner may still hold (its updates count stale).
  return std::make_unique<Table>(TablePartsFrom(config.replay()),
                                 TransitionShape{layout.obs_dim, layout.action_width()},
                                 TableOptions{false, util::WallNanos()});
}

int RunReplayService(const config::Config& config, const dds::TransitionLayout& layout,
                     const ReplayServiceOptions& options, metrics::Registry* metrics) {
  std::unique_ptr<Table> table;
  try {
    table = MakeReplayTable(config, layout);
  } catch (const std::bad_alloc&) {
    const TransitionShape shape{layout.obs_dim, layout.action_width()};
    spdlog::error("replay: cannot allocate the table's {} MB ring (replay.capacity {}): lower replay.capacity",
                  (config.replay().capacity() * shape.BytesPerTransition()) >> 20, config.replay().capacity());
    return 2;
  }
  if (config.replay().prefault()) {
    // Before any DDS endpoint exists: actors that matched would otherwise
    // queue batches while the ring is mapped in.
    const auto t0 = Clock::now();
    if (const Status s = table->MapInRing(); !s.ok()) {
      spdlog::error("replay: {}", s.message());
      return 2;
    }
    spdlog::info("replay: mapped in the table's {} MB ring in {:.2f} s (replay.prefault)", table->RingBytes() >> 20,
                 std::chrono::duration<double>(Clock::now() - t0).count());
  }
  dds::DdsContext dds(config.transport(), "replay", dds::SecurityRole::kReplay);
  dds.WatchOwnShmPorts();  // a process cut off from later peers restarts (docs/QOS.md)
  ReplayService service(config, layout, std::move(table), &dds, util::StopToken(), options, metrics);
  return service.Run();
}

}  // namespace dtd3::replay
