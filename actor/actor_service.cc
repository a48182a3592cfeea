#include "actor/actor_service.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "actor/actor_core.h"
#include "actor/atrem_sample_collector.h"
#include "actor/insert_credit_gate.h"
#include "actor/rollout_worker.h"
#include "actor/weights_bundle.h"
#include "actor/weights_version_gate.h"
#include "common/dds/endpoints.h"
#include "common/dds/logged_source_pin.h"
#include "common/dds/status_publisher.h"
#include "common/dds/weights_signature.h"
#include "common/dds/wire_checks.h"
#include "common/nn/policy.h"
#include "common/perception/front_end.h"
#include "common/planners/apf_planner.h"
#include "common/planners/mpc_planner.h"
#include "common/policy/network_policy.h"
#include "common/policy/policy_head.h"
#include "common/policy/state_dim.h"
#include "common/util/clock.h"
#include "common/util/logging.h"
#include "common/util/mutex.h"
#include "common/util/phase_clock.h"
#include "common/util/process_identity.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::actor {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class ActorService::Impl {
 public:
  Impl(const config::Config& config, int actor_id, std::unique_ptr<ActorCore> core, dds::DdsContext* dds,
       util::StopToken stop, metrics::Registry* metrics)
      : config_(config),
        actor_id_(actor_id),
        incarnation_(util::WallNanos() ^ (static_cast<uint64_t>(getpid()) << 48)),
        core_(std::move(core)),
        network_(core_->network),
        front_(core_->front),
        worker_(core_->worker),
        layout_(worker_.layout()),
        dds_(dds),
        stop_(std::move(stop)),
        transitions_(dds_, dds::topics::kTransitions, stop_),
        episodes_(dds_, dds::topics::kEpisodes, stop_),
        status_(dds_, "actor", actor_id, incarnation_, metrics),
        weights_(dds_, dds::topics::kWeights),
        credits_(dds_, dds::topics::kInsertCredits),
        credit_source_("actor " + std::to_string(actor_id), "insert credit", "replay server",
                       std::chrono::milliseconds(1000)) {
    if (!config.transport().weights_key_file().empty()) {
      key_.emplace(dds::WeightsKey::FromFile(config.transport().weights_key_file()));
    }
    msg_.host(util::HostName());
    msg_.pid(util::ProcessId());
    expected_.policy_layout_hash = network_.LayoutHash();
    expected_.policy_floats = network_.num_parameters();
    if (front_.atrem != nullptr) {
      expected_.atrem_layout_hash = front_.atrem->LayoutHash();
      expected_.atrem_floats = front_.atrem->num_parameters();
      expected_.atrem_online = config.perception().online().train();
    }
    if (expected_.atrem_online) {
      const int batch = config.perception().online().batch_samples();
      collector_ = std::make_unique<AtremSampleCollector>(config, worker_.num_envs(),
                                                          ActorCore::WorkerConfig(config, actor_id).seed(), 8 * batch);
      collector_->Observe(worker_.envs(), nullptr);  // the copies' first frames
      atrem_writer_ = std::make_unique<AtremSamplesWriter>(dds_, dds::topics::kAtremSamples, stop_);
      atrem_msg_.layout_hash(expected_.atrem_layout_hash);
      atrem_msg_.actor_id(static_cast<uint32_t>(actor_id));
      atrem_msg_.incarnation(incarnation_);
      atrem_msg_.input_floats(static_cast<uint16_t>(collector_->input_floats()));
    }
  }

  int Run(int64_t max_env_steps) {
    spdlog::info(
        "actor {} (host {} pid {} incarnation {}): {} env copies, state dim {} (perception pag_kf {} atrem {}), {} "
        "policy head, batches of {} transitions, domain {} namespace '{}' profile {}",
        actor_id_, util::HostName(), util::ProcessId(), incarnation_, worker_.num_envs(), layout_.obs_dim,
        config_.perception().pag_kf(), config_.perception().atrem(), nn::PolicyHeadName(network_.head()),
        config_.actor().batch_transitions(), config_.transport().domain_id(), dds_->run_namespace(), dds_->profile());
    if (key_.has_value()) {
      spdlog::info("actor {}: applying only weights signed with the key in {}", actor_id_,
                   config_.transport().weights_key_file());
    } else {
      spdlog::warn(
          "actor {}: weights are NOT verified (transport.weights_key_file is empty): any participant on the domain can "
          "publish weights this actor runs (docs/SECURITY.md, \"Signed weights\")",
          actor_id_);
    }
    const auto period = std::chrono::duration<double>(config_.run().status_period_s());
    auto next_status = Clock::now() + period;
    auto last_time = Clock::now();
    int64_t last_steps = 0;
    // Counters() is valid from the start (its incarnation is fixed), not
    // only after the first status report.
    PublishCounters();
    const double max_rate = config_.actor().max_env_steps_per_s();
    const auto tick_period = std::chrono::duration<double>(max_rate > 0 ? worker_.num_envs() / max_rate : 0.0);
    auto next_tick = Clock::now();
    while (!stop_.StopRequested() && (max_env_steps <= 0 || worker_.env_steps() < max_env_steps)) {
      PollCredits();
      if (!gate_.MayStep(Clock::now())) {
        // The replay server's rate limiter has no room for more: wait for
        // the learner to sample (the next credit), still taking weights.
        // What is produced goes out first, so the learner can sample it
        // (holding it back could stall both sides).
        {
          auto sending = phases_.Time(kSend);
          if (worker_.pending() > 0) SendBatch(worker_.pending());
          SendEpisodes();
        }
        const auto wait_start = Clock::now();
        std::this_thread::sleep_for(1ms);
        const double waited = std::chrono::duration<double>(Clock::now() - wait_start).count();
        credit_wait_s_ += waited;
        phases_.Add(kCreditWait, waited);
        PollWeightsTimed();
        next_tick = Clock::now();  // pacing restarts after a wait, no burst
      } else {
        if (max_rate > 0) {
          // Pace without drift: ticks at fixed times, never catching up in bursts.
          next_tick = std::max(next_tick + std::chrono::duration_cast<Clock::duration>(tick_period),
                               Clock::now() - std::chrono::duration_cast<Clock::duration>(tick_period));
          auto pacing = phases_.Time(kPace);
          std::this_thread::sleep_until(next_tick);
        }
        PollWeightsTimed();  // between ticks only
        {
          auto ticking = phases_.Time(kTick);
          worker_.Tick();
          if (collector_ != nullptr) collector_->Observe(worker_.envs(), worker_.last_results());
        }
        auto sending = phases_.Time(kSend);
        if (collector_ != nullptr) SendAtremSamples();
        gate_.OnProduced(worker_.num_envs());
        while (worker_.pending() >= config_.actor().batch_transitions()) {
          // False when stopped before a replay server was found: nothing was
          // taken, so looping on would spin (and log) forever.
          if (!SendBatch(config_.actor().batch_transitions())) break;
        }
        SendEpisodes();
      }
      if (Clock::now() >= next_status) {
        next_status = Clock::now() + std::chrono::duration_cast<Clock::duration>(period);  // no burst after a stall
        const double dt = std::chrono::duration<double>(Clock::now() - last_time).count();
        last_time = Clock::now();
        Report((worker_.env_steps() - last_steps) / dt, dt);
        last_steps = worker_.env_steps();
      }
    }
    // Flush what is left (the replay server stops after the actors), then
    // wait until it is acknowledged so nothing is cut off at exit.
    if (worker_.pending() > 0) SendBatch(worker_.pending());
    SendEpisodes();
    if (!transitions_.WaitForAcks(5s).ok()) spdlog::warn("actor {}: not every transition was acknowledged", actor_id_);
    episodes_.WaitForAcks(1s);
    Report(0, 0);
    status_.Flush();
    spdlog::info("actor {}: stopped after {} env steps, {} episodes, {} transitions sent, {} unsent", actor_id_,
                 worker_.env_steps(), worker_.episodes(), sent_transitions_, unsent_transitions_);
    return 0;
  }

  ActorCounters Counters() const {
    util::MutexLock lock(counters_mu_);
    return counters_;
  }

 private:
  // What Counters() returns, copied at every status report (the counters
  // themselves belong to Run's thread; nothing per loop or per tick).
  void PublishCounters() {
    ActorCounters c;
    c.incarnation = incarnation_;
    c.env_steps = worker_.env_steps();
    c.episodes = worker_.episodes();
    c.transitions_sent = sent_transitions_;
    c.batches_sent = seq_no_;
    c.policy_incarnation = policy_incarnation_;
    c.policy_version = version_;
    c.weights_applied = applied_weights_;
    c.weights_rejected = rejected_weights_;
    c.weights_dropped = dropped_weights_;
    c.weights_bad_signature = bad_signature_weights_;
    c.credit_wait_s = credit_wait_s_;
    c.credits_refused = credit_source_.refused();
    util::MutexLock lock(counters_mu_);
    counters_ = c;
  }

  void PollCredits(std::chrono::milliseconds timeout = 0ms) {
    credits_.Take(
        [&](wire::InsertCredit& c, uint64_t writer, std::chrono::nanoseconds received) {
          if (!dds::InsertCreditOk(c)) return;  // a foreign or newer format: ignore
          // One replay server grants credit: another writer on the topic
          // cannot hold this actor back (or let it run ahead) while it is
          // live (dds::SourcePin).
          const auto now = Clock::now();
          if (credit_source_.Offer(writer, received) == dds::SourcePin::Verdict::kOtherWriter) return;
          gate_.OnCredit(c.headroom(), c.senders(), worker_.pending(), now);
        },
        timeout);
  }

  // Applies the newest bundle whole, between ticks: its version decided by
  // the version gate (weights_version_gate.h), its content by
  // CheckWeightsBundle (weights_bundle.h).
  void PollWeights() {
    weights_.Take(
        [&](wire::Weights& w) {
          const double now_s = std::chrono::duration<double>(Clock::now() - started_).count();
          if (w.learner_id() != kRunLearnerId) {
            ++rejected_weights_;
            uint64_t suppressed = 0;
            if (weights_log_.ShouldLog(&suppressed)) {
              spdlog::warn(
                  "actor {}: rejected weights version {}: learner_id {} is not the run's learner ({}) [{} "
                  "suppressed]",
                  actor_id_, w.version(), w.learner_id(), kRunLearnerId, suppressed);
            }
            return;
          }
          // Before the version gate sees it: an unverified bundle must not
          // move the gate's state either.
          if (key_.has_value() && !key_->Verifies(w)) {
            ++rejected_weights_;
            ++bad_signature_weights_;
            uint64_t suppressed = 0;
            if (signature_log_.ShouldLog(&suppressed)) {
              spdlog::warn(
                  "actor {}: refused weights ({}, {}): {} (not signed with this run's key, "
                  "transport.weights_key_file); keeping ({}, {}) [{} suppressed]",
                  actor_id_, w.incarnation(), w.version(), w.signature().empty() ? "no signature" : "bad signature",
                  policy_incarnation_, version_, suppressed);
            }
            return;
          }
          const WeightsVersionGate::Decision decision = version_gate_.Offer(w.incarnation(), w.version(), now_s);
          if (decision == WeightsVersionGate::Decision::kAlreadyHave) return;  // transient-local redelivery
          if (decision == WeightsVersionGate::Decision::kDropOlder) {
            // A bundle of an earlier learner life (a late redelivery after a
            // restart): never newer than what we run.
            ++dropped_weights_;
            uint64_t suppressed = 0;
            if (weights_log_.ShouldLog(&suppressed)) {
              spdlog::info(
                  "actor {}: dropped weights ({}, {}) of an earlier learner incarnation than ({}, {}) [{} "
                  "suppressed]",
                  actor_id_, w.incarnation(), w.version(), policy_incarnation_, version_, suppressed);
            }
            return;
          }
          BundleParts parts;
          const util::Status why = CheckWeightsBundle(w, expected_, &parts);
          if (!why.ok()) {
            ++rejected_weights_;
            uint64_t suppressed = 0;
            if (weights_log_.ShouldLog(&suppressed)) {
              spdlog::warn("actor {}: rejected weights version {}: {}; keeping version {} [{} suppressed]", actor_id_,
                           w.version(), why.message(), version_, suppressed);
            }
            return;
          }
          if (decision == WeightsVersionGate::Decision::kFollowBack) {
            ++followed_back_;
            spdlog::warn(
                "actor {}: weights ({}, {}) were not followed by a newer bundle for {:.0f} s while ({}, ...) kept "
                "publishing: following it from version {} (a version that ran ahead of the learner)",
                actor_id_, policy_incarnation_, version_, kFollowBackAfterS, w.incarnation(), w.version());
          }
          version_gate_.Applied(w.incarnation(), w.version(), now_s);
          network_.LoadFlatParameters(parts.policy->params().data(), parts.policy->params().size());
          if (parts.atrem != nullptr) {
            front_.atrem->LoadFlatParameters(parts.atrem->params().data(), parts.atrem->params().size());
            atrem_step_ = w.atrem_step();
          }
          if (w.incarnation() != policy_incarnation_ && applied_weights_ > 0) {
            spdlog::info("actor {}: learner restarted: now running its incarnation {} from version {} (was {}, {})",
                         actor_id_, w.incarnation(), w.version(), policy_incarnation_, version_);
          }
          policy_incarnation_ = w.incarnation();
          version_ = w.version();
          learner_step_ = w.learner_step();
          weights_latency_ms_ =
              (static_cast<double>(util::WallNanos()) - static_cast<double>(w.publish_time_ns())) * 1e-6;
          if (applied_weights_ == 0) {
            first_weights_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - started_).count();
            spdlog::info(
                "actor {}: applied weights version {} (learner step {}, {:.2f} ms after publish, {:.0f} ms "
                "after start)",
                actor_id_, version_, learner_step_, weights_latency_ms_, first_weights_ms_);
          }
          ++applied_weights_;
        },
        0ms);
  }

  // Sends collected ATREM samples in batches of perception.online.
  // batch_samples. Without a learner reading them they stay in the
  // collector, whose ring then drops the oldest (counted).
  void SendAtremSamples() {
    const int batch = config_.perception().online().batch_samples();
    while (collector_->pending() >= batch && atrem_writer_->matched() > 0) {
      const int n = collector_->Take(batch, &atrem_msg_.inputs(), &atrem_msg_.targets_m(), &atrem_msg_.baseline_m());
      atrem_msg_.seq_no(atrem_seq_no_);
      atrem_msg_.count(static_cast<uint32_t>(n));
      if (!atrem_writer_->Write(atrem_msg_, 100ms).ok()) {
        atrem_unsent_ += n;
        return;
      }
      ++atrem_seq_no_;
      atrem_sent_ += n;
    }
  }

  // Blocks until a replay server reads transitions (a batch written with no
  // reader would be lost: the stream is VOLATILE). False if stopped first.
  bool AwaitReplay() {
    if (transitions_.matched() > 0) return true;
    spdlog::info("actor {}: waiting for a replay server", actor_id_);
    while (!stop_.StopRequested()) {
      if (transitions_.WaitForMatch(1, 100ms).ok()) {
        spdlog::info("actor {}: replay server found", actor_id_);
        // Its first insert credit follows at once: wait for it (bounded), so
        // the actor does not overfill the rate limiter before it knows the
        // headroom.
        const auto until = Clock::now() + 2s;
        // Weights keep arriving meanwhile (a late actor must not wait for them).
        while (!gate_.has_credit() && Clock::now() < until && !stop_.StopRequested()) {
          PollCredits(10ms);
          PollWeights();
        }
        return true;
      }
    }
    return false;
  }

  bool SendBatch(int n) {
    if (!AwaitReplay()) return false;
    msg_.layout_hash(layout_.Hash());
    msg_.actor_id(static_cast<uint32_t>(actor_id_));
    msg_.seq_no(seq_no_);
    msg_.incarnation(incarnation_);
    msg_.policy_incarnation(policy_incarnation_);
    msg_.policy_version(version_);
    msg_.obs_dim(static_cast<uint16_t>(layout_.obs_dim));
    msg_.act_dim(static_cast<uint16_t>(layout_.act_dim));
    const int got = worker_.TakeBatch(n, &msg_.data(), &msg_.flags());
    msg_.count(static_cast<uint32_t>(got));
    // Backpressure: Write blocks while the replay server's queue is full.
    // A batch that still cannot be queued is counted, never hidden.
    if (const util::Status st = transitions_.Write(msg_, 30s); !st.ok()) {
      unsent_transitions_ += got;
      if (st.code() != util::StatusCode::kCancelled) {
        spdlog::warn("actor {}: {} transitions not sent (replay server gone?): {}", actor_id_, got, st.message());
      }
      return false;
    }
    ++seq_no_;
    sent_transitions_ += got;
    return true;
  }

  void SendEpisodes() {
    for (const env::EpisodeMetrics& m : worker_.TakeEpisodes()) {
      wire::EpisodeReport e;
      e.layout_hash(dds::kEpisodeReportVersion);
      e.actor_id(static_cast<uint32_t>(actor_id_));
      e.seq_no(episode_seq_++);
      e.policy_version(version_);
      e.outcome(static_cast<int32_t>(m.outcome));
      e.steps(m.steps);
      e.flight_time_s(m.flight_time_s);
      e.trajectory_m(m.trajectory_m);
      e.energy(m.energy);
      e.episode_cost(m.episode_cost);
      e.episode_return(m.episode_return);
      e.min_gap_m(std::isfinite(m.min_gap_m) ? m.min_gap_m : 1e9);
      if (!episodes_.Write(e, 1s).ok()) ++unsent_episodes_;
    }
  }

  void PollWeightsTimed() {
    auto polling = phases_.Time(kWeights);
    PollWeights();
  }

  // `window_s`: the seconds since the previous report (0 at the end).
  void Report(double steps_per_s, double window_s) {
    PublishCounters();
    const util::PhaseClock::Fractions time = phases_.Take(window_s);
    char json[1024];
    std::snprintf(
        json, sizeof json,
        "{\"env_steps\":%lld,\"env_steps_per_s\":%.1f,\"episodes\":%lld,\"transitions_sent\":%lld,"
        "\"transitions_unsent\":%lld,\"episodes_unsent\":%lld,\"policy_incarnation\":%llu,\"policy_version\":%llu,"
        "\"learner_step\":%llu,\"weights_latency_ms\":%.3f,\"weights_applied\":%llu,"
        "\"weights_rejected\":%llu,\"weights_dropped\":%llu,\"weights_followed_back\":%llu,\"weights_bad_signature\":%"
        "llu,\"write_retries\":%llu,"
        "\"first_weights_ms\":%.1f,\"credit_wait_s\":%.3f,\"credits_refused\":%llu}",
        static_cast<long long>(worker_.env_steps()), steps_per_s, static_cast<long long>(worker_.episodes()),
        static_cast<long long>(sent_transitions_), static_cast<long long>(unsent_transitions_),
        static_cast<long long>(unsent_episodes_), static_cast<unsigned long long>(policy_incarnation_),
        static_cast<unsigned long long>(version_), static_cast<unsigned long long>(learner_step_), weights_latency_ms_,
        static_cast<unsigned long long>(applied_weights_), static_cast<unsigned long long>(rejected_weights_),
        static_cast<unsigned long long>(dropped_weights_), static_cast<unsigned long long>(followed_back_),
        static_cast<unsigned long long>(bad_signature_weights_),
        static_cast<unsigned long long>(transitions_.retries()), first_weights_ms_, credit_wait_s_,
        static_cast<unsigned long long>(credit_source_.refused()));
    spdlog::info(
        "actor {}: env steps/s {:.0f} env steps {} episodes {} sent {} policy version {} (learner step {}) "
        "weights rejected {} waited for insert credit {:.1f} s",
        actor_id_, steps_per_s, worker_.env_steps(), worker_.episodes(), sent_transitions_, version_, learner_step_,
        rejected_weights_, credit_wait_s_);
    if (!worker_.mixture().empty()) spdlog::info("actor {}: mixture {}", actor_id_, worker_.mixture().Summary());
    if (window_s > 0) spdlog::info("actor {}: time {}", actor_id_, phases_.Summary(time));
    std::string status_json(json);
    status_json.insert(status_json.size() - 1, phases_.Json(time));
    if (collector_ != nullptr) {
      char extra[256];
      std::snprintf(extra, sizeof extra,
                    ",\"atrem_step\":%llu,\"atrem_labelled\":%lld,\"atrem_samples_sent\":%lld,"
                    "\"atrem_samples_unsent\":%lld,\"atrem_samples_dropped\":%lld",
                    static_cast<unsigned long long>(atrem_step_), static_cast<long long>(collector_->labelled()),
                    static_cast<long long>(atrem_sent_), static_cast<long long>(atrem_unsent_),
                    static_cast<long long>(collector_->dropped()));
      status_json.insert(status_json.size() - 1, extra);
    }
    status_.Publish(status_json);
  }

  // Where Run's thread spends its wall time (status "time_*" fields): the
  // tick (simulator, front end, policy), the pace's sleep, waiting for
  // insert credit, DDS sends, taking and applying weights.
  enum Phase : size_t { kTick, kPace, kCreditWait, kSend, kWeights };
  util::PhaseClock phases_{{"tick", "pace", "credit_wait", "send", "weights"}};

  const config::Config config_;
  const int actor_id_;
  const uint64_t incarnation_;
  const std::unique_ptr<ActorCore> core_;
  nn::PolicyNetwork& network_;             // core_->network
  perception::PerceptionFrontEnd& front_;  // core_->front
  RolloutWorker& worker_;                  // core_->worker
  const dds::TransitionLayout layout_;
  dds::DdsContext* const dds_;  // not owned: outlives the service
  const util::StopToken stop_;
  dds::TypedWriter<wire::TransitionBatch, wire::TransitionBatchPubSubType> transitions_;
  dds::TypedWriter<wire::EpisodeReport, wire::EpisodeReportPubSubType> episodes_;
  dds::StatusPublisher status_;
  dds::TypedReader<wire::Weights, wire::WeightsPubSubType> weights_;
  dds::TypedReader<wire::InsertCredit, wire::InsertCreditPubSubType> credits_;
  using AtremSamplesWriter = dds::TypedWriter<wire::AtremSamples, wire::AtremSamplesPubSubType>;
  BundleExpectation expected_;                       // what a bundle must hold to be applied
  std::unique_ptr<AtremSampleCollector> collector_;  // online ATREM training only
  std::unique_ptr<AtremSamplesWriter> atrem_writer_;
  wire::AtremSamples atrem_msg_;  // reused
  uint64_t atrem_seq_no_ = 0;
  uint64_t atrem_step_ = 0;  // ATREM training steps of the applied bundle
  int64_t atrem_sent_ = 0, atrem_unsent_ = 0;
  InsertCreditGate gate_;
  // The replay server's writer of credits; another is ignored while it is
  // live (a restarted server's new writer takes over after 1 s of silence,
  // half the gate's stale limit).
  dds::LoggedSourcePin credit_source_;
  double credit_wait_s_ = 0.0;  // time spent waiting for insert credit
  wire::TransitionBatch msg_;   // reused: no allocation per batch in steady state
  util::RateLimitedLog weights_log_;
  util::RateLimitedLog signature_log_;
  std::optional<dds::WeightsKey> key_;  // transport.weights_key_file: apply only bundles it verifies
  uint64_t bad_signature_weights_ = 0;
  uint64_t seq_no_ = 0;
  uint64_t episode_seq_ = 0;
  // The running policy's bundle version (incarnation, counter), compared in
  // that order (idl/wire.idl Weights).
  uint64_t policy_incarnation_ = 0;
  uint64_t version_ = 0;
  uint64_t learner_step_ = 0;
  uint64_t applied_weights_ = 0;
  uint64_t rejected_weights_ = 0;
  uint64_t dropped_weights_ = 0;  // bundles of an earlier learner incarnation
  // The learner id of every run (the learner service publishes as 0).
  static constexpr uint32_t kRunLearnerId = 0;
  static constexpr double kFollowBackAfterS = 3.0;
  WeightsVersionGate version_gate_{kFollowBackAfterS};
  uint64_t followed_back_ = 0;  // times a version that ran ahead was left
  double weights_latency_ms_ = 0;
  double first_weights_ms_ = -1;  // from start to the first applied weights
  const Clock::time_point started_ = Clock::now();
  int64_t sent_transitions_ = 0;
  int64_t unsent_transitions_ = 0;
  int64_t unsent_episodes_ = 0;
  mutable util::Mutex counters_mu_;
  ActorCounters counters_ GUARDED_BY(counters_mu_);
};

ActorService::ActorService(const config::Config& config, int actor_id, std::unique_ptr<ActorCore> core,
                           dds::DdsContext* dds, util::StopToken stop, metrics::Registry* metrics)
    : impl_(std::make_unique<Impl>(config, actor_id, std::move(core), dds, std::move(stop), metrics)) {}

ActorService::~ActorService() = default;

int ActorService::Run(int64_t max_env_steps) { return impl_->Run(max_env_steps); }

ActorCounters ActorService::Counters() const { return impl_->Counters(); }

int RunActorService(const config::Config& config, int actor_id, int64_t max_env_steps, metrics::Registry* metrics) {
  dds::DdsContext dds(config.transport(), "actor-" + std::to_string(actor_id), dds::SecurityRole::kActor);
  dds.WatchOwnShmPorts();  // a process cut off from later peers restarts (docs/QOS.md)
  ActorService service(config, actor_id, std::make_unique<ActorCore>(config, actor_id), &dds, util::StopToken(),
                       metrics);
  return service.Run(max_env_steps);
}

}  // namespace dtd3::actor
