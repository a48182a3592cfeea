#include "learner/learner_service.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/dds/logged_source_pin.h"
#include "common/dds/status_publisher.h"
#include "common/dds/weights_signature.h"
#include "common/dds/wire_checks.h"
#include "common/dds/writer_sequence.h"
#include "common/env/types.h"
#include "common/policy/state_dim.h"
#include "common/util/check.h"
#include "common/util/clock.h"
#include "common/util/logging.h"
#include "common/util/mutex.h"
#include "common/util/phase_clock.h"
#include "common/util/process_identity.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"
#include "learner/agent.h"
#include "learner/agent_factory.h"
#include "learner/atrem_online.h"
#include "learner/batch_view.h"
#include "learner/episode_window.h"
#include "learner/learner_checkpoint.h"

namespace dtd3::learner {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

}  // namespace

class LearnerService::Impl {
 public:
  Impl(const config::Config& config, int learner_id, std::unique_ptr<Agent> agent, dds::DdsContext* dds,
       util::StopToken stop, metrics::Registry* metrics)
      : config_(config),
        learner_id_(learner_id),
        layout_(policy::TransitionLayoutFor(config)),
        agent_(std::move(agent)),
        checkpoint_dir_(LearnerCheckpointDir(config)),
        dds_(dds),
        stop_(std::move(stop)),
        requests_(dds_, dds::topics::kSampleRequests, stop_),
        priorities_(dds_, dds::topics::kPriorities, stop_),
        weights_(dds_, dds::topics::kWeights, stop_),
        status_(dds_, "learner", learner_id, incarnation_, metrics),
        batches_(dds_, dds::topics::kSampleBatches),
        episodes_reader_(dds_, dds::topics::kEpisodes),
        episodes_(100) {
    DTD3_CHECK(agent_ != nullptr);
    if (!config.transport().weights_key_file().empty()) {
      key_.emplace(dds::WeightsKey::FromFile(config.transport().weights_key_file()));
    }
    if (config.perception().atrem() && config.perception().online().train()) {
      atrem_samples_ = std::make_unique<AtremSamplesReader>(dds_, dds::topics::kAtremSamples);
    }
  }

  LearnerCounters Counters() const {
    util::MutexLock lock(counters_mu_);
    return counters_;
  }

  int Run() {
    const util::StatusOr<bool> resumed = ResumeLearner(config_, agent_.get());
    if (!resumed.ok()) {
      spdlog::error("learner: cannot resume: {}", resumed.status().message());
      return 1;
    }
    if (*resumed) spdlog::info("learner: resumed from {} at update {}", checkpoint_dir_, agent_->updates());
    if (atrem_samples_ != nullptr) {
      util::StatusOr<std::unique_ptr<AtremOnline>> atrem = StartOnlineAtrem(config_);
      if (!atrem.ok()) {
        spdlog::error("learner: cannot start: {}", atrem.status().message());
        return 1;
      }
      atrem_ = std::move(*atrem);
    }
    spdlog::info(
        "learner (host {} pid {} incarnation {}): agent {} state dim {} batch {} in flight {} publish every {} "
        "updates, domain {} namespace '{}' profile {}",
        util::HostName(), util::ProcessId(), incarnation_, config::AgentConfig::Kind_Name(config_.agent().kind()),
        layout_.obs_dim, config_.agent().batch_size(), config_.learner().requests_in_flight(),
        config_.learner().publish_every_updates(), config_.transport().domain_id(), dds_->run_namespace(),
        dds_->profile());
    if (key_.has_value()) {
      spdlog::info("learner: signing every weights bundle with the key in {}", config_.transport().weights_key_file());
    } else {
      spdlog::warn(
          "learner: weights are NOT signed (transport.weights_key_file is empty): anyone on the domain can publish "
          "weights the actors will run (docs/SECURITY.md, \"Signed weights\")");
    }
    PublishWeights();
    const auto period = std::chrono::duration<double>(config_.run().status_period_s());
    const auto checkpoint_period = std::chrono::duration<double>(config_.learner().checkpoint_every_s());
    const auto start = Clock::now();
    auto next_status = start + period;
    auto next_checkpoint = start + checkpoint_period;
    auto last_time = start;
    int64_t last_updates = agent_->updates();
    double busy_s = 0;
    const int64_t budget = config_.run().budget_updates();
    while (!stop_.StopRequested() && (budget <= 0 || agent_->updates() < budget)) {
      IssueRequests();
      const auto take_start = Clock::now();
      double handled_s = 0;  // of the Take below, the time spent on batches
      batches_.Take(
          [&](wire::SampleBatch& b, uint64_t writer, std::chrono::nanoseconds received) {
            // Several batches can be in flight: none past the budget (its
            // samples are simply not used).
            if (budget > 0 && agent_->updates() >= budget) return;
            const auto t0 = Clock::now();
            switch (batch_source_.Offer(writer, received)) {
              case dds::SourcePin::Verdict::kOtherWriter:
                held_batches_.Hold(writer, b);  // a restarted replay server's, if it takes over
                return;
              case dds::SourcePin::Verdict::kNewlyPinned:
                for (wire::SampleBatch& h : held_batches_.Release(writer)) Learn(h);
                break;
              case dds::SourcePin::Verdict::kPinned:
                break;
            }
            Learn(b);
            // Refill at once: one new request per batch used, so the
            // replay server always has requests_in_flight to answer while
            // this loop trains on what arrived (refilling only after the
            // Take returned drained the pipeline every round: the learner
            // then waited one round trip per requests_in_flight updates).
            IssueRequests();
            const double d = std::chrono::duration<double>(Clock::now() - t0).count();
            busy_s += d;
            handled_s += d;
          },
          20ms, config_.learner().requests_in_flight());
      // Blocked for a sample batch (or taking it off the reader).
      phases_.Add(kWaitSamples, std::chrono::duration<double>(Clock::now() - take_start).count() - handled_s);
      if (atrem_samples_ != nullptr) {
        atrem_samples_->Take([&](wire::AtremSamples& m) { AddAtremSamples(m); }, 0ms);
      }
      episodes_reader_.Take(
          [&](wire::EpisodeReport& e, uint64_t writer) {
            if (!dds::EpisodeReportOk(e)) {
              ++rejected_episodes_;
              return;
            }
            // A report re-sent after a rematch counts once (its cost
            // would otherwise count twice for the Lagrange multiplier).
            if (!episode_sequence_.Offer(writer, e.seq_no())) return;
            episodes_.Add(e);
            EpisodeReport report;
            report.cost = e.episode_cost();
            report.ret = e.episode_return();
            report.success = e.outcome() == static_cast<int32_t>(env::Outcome::kGoal);
            report.length = e.steps();
            agent_->OnEpisode(report);
          },
          0ms);
      const auto now = Clock::now();
      if (now >= next_checkpoint) {
        next_checkpoint += checkpoint_period;
        SaveCheckpoint();
      }
      if (now >= next_status) {
        next_status = Clock::now() + std::chrono::duration_cast<Clock::duration>(period);  // no burst after a stall
        const double dt = std::chrono::duration<double>(now - last_time).count();
        Report((agent_->updates() - last_updates) / dt, busy_s / dt, dt);
        last_time = now;
        last_updates = agent_->updates();
        busy_s = 0;
      }
    }
    PublishWeights();
    SaveCheckpoint();
    Report(0, 0, 0);
    status_.Flush();
    spdlog::info("learner: stopped at update {}; checkpoint {}", agent_->updates(), checkpoint_dir_);
    return 0;
  }

 private:
  using AtremSamplesReader = dds::TypedReader<wire::AtremSamples, wire::AtremSamplesPubSubType>;

  // What Counters() returns, copied at every status report (the counters
  // themselves belong to Run's thread; nothing per loop or per tick).
  void PublishCounters() {
    LearnerCounters c;
    c.updates = agent_->updates();
    c.weights_incarnation = incarnation_;
    c.weights_version = version_;
    c.samples_consumed = samples_consumed_;
    c.rejected_batches = rejected_batches_;
    c.rejected_episodes = rejected_episodes_;
    c.foreign_batches = batch_source_.refused();
    c.duplicate_episodes = episode_sequence_.duplicates();
    c.expired_requests = expired_requests_;
    c.episodes = static_cast<uint64_t>(episodes_.total());
    c.replay_present = replay_present_;
    util::MutexLock lock(counters_mu_);
    counters_ = c;
  }

  void AddAtremSamples(const wire::AtremSamples& m) {
    std::string why;
    const size_t n = m.count();
    if (m.layout_hash() != atrem_->network().LayoutHash()) {
      why = "layout hash " + std::to_string(m.layout_hash()) + " != " + std::to_string(atrem_->network().LayoutHash());
    } else if (n == 0 || m.inputs().size() != n * m.input_floats() || m.targets_m().size() != 2 * n ||
               m.baseline_m().size() != 2 * n) {
      why = "inconsistent sizes for count " + std::to_string(n);
    } else if (const util::Status st = atrem_->Add(m.inputs().data(), m.targets_m().data(), m.baseline_m().data(),
                                                   static_cast<int>(n), m.input_floats());
               !st.ok()) {
      why = st.message();
    }
    if (why.empty()) return;
    ++rejected_atrem_samples_;
    uint64_t suppressed = 0;
    if (reject_log_.ShouldLog(&suppressed)) {
      spdlog::warn("learner: rejected ATREM samples of actor {}: {} [{} suppressed]", m.actor_id(), why, suppressed);
    }
  }

  void IssueRequests() {
    const auto now = Clock::now();
    // Requests written with no replay reader are lost (VOLATILE): issue only
    // when one is matched, and start afresh when it (re)appears.
    const bool replay_present = requests_.matched() > 0 && batches_.matched() > 0;
    if (replay_present != replay_present_) {
      replay_present_ = replay_present;
      outstanding_.clear();
      spdlog::info("learner: replay server {}", replay_present ? "found" : "lost; waiting for it");
    }
    if (!replay_present) return;
    for (auto it = outstanding_.begin(); it != outstanding_.end();) {
      if (now - it->second > kRequestTimeout) {
        ++expired_requests_;
        spdlog::warn("learner: sample request {} unanswered for {} s; re-issuing", it->first,
                     std::chrono::duration_cast<std::chrono::seconds>(kRequestTimeout).count());
        it = outstanding_.erase(it);
      } else {
        ++it;
      }
    }
    while (static_cast<int>(outstanding_.size()) < config_.learner().requests_in_flight()) {
      wire::SampleRequest r;
      r.layout_hash(layout_.Hash());
      r.learner_id(static_cast<uint32_t>(learner_id_));
      r.request_id(next_request_id_);
      r.batch_size(static_cast<uint32_t>(config_.agent().batch_size()));
      if (!requests_.Write(r, 100ms).ok()) break;  // replay not there yet: try next loop
      outstanding_[next_request_id_++] = now;
    }
  }

  void Reject(const std::string& why) {
    ++rejected_batches_;
    uint64_t suppressed = 0;
    if (reject_log_.ShouldLog(&suppressed)) {
      spdlog::warn("learner: rejected a sample batch: {} [{} suppressed]", why, suppressed);
    }
  }

  void Learn(wire::SampleBatch& b) {
    if (b.learner_id() != static_cast<uint32_t>(learner_id_)) return;  // another learner's
    // A batch for a request we already gave up on (re-issued after the
    // time-out) is still good data: train on it.
    if (b.request_id() == 0 || b.request_id() >= next_request_id_) {
      return Reject("unknown request id " + std::to_string(b.request_id()));
    }
    outstanding_.erase(b.request_id());
    const size_t n = b.count();
    if (b.layout_hash() != layout_.Hash()) return Reject("layout hash " + std::to_string(b.layout_hash()));
    if (b.obs_dim() != layout_.obs_dim || b.act_dim() != layout_.act_dim) {
      return Reject("dims (" + std::to_string(b.obs_dim()) + ", " + std::to_string(b.act_dim()) + ")");
    }
    if (n == 0 || b.data().size() != n * layout_.floats_per_item() ||
        b.flags().size() != n * dds::TransitionLayout::kFlagsPerItem || b.keys().size() != n ||
        b.is_weights().size() != n) {
      return Reject("inconsistent sizes for count " + std::to_string(n));
    }
    const Batch batch = batch_view_.Of(
        layout_, b.data().data(), b.flags().data(),
        config_.replay().sampler() == config::ReplayConfig::PRIORITIZED ? b.is_weights().data() : nullptr, n);
    if (batch.is_weights != nullptr) {
      // What the agent is given (status: min_is_weight): 1 everywhere means
      // the replay's priorities never reached the loss.
      float lowest = 1.0f;
      for (size_t i = 0; i < n; ++i) lowest = std::min(lowest, batch.is_weights[i]);
      min_is_weight_ = lowest;
    }
    const auto update_start = Clock::now();
    const UpdateStats stats = agent_->Update(batch);
    phases_.Add(kUpdate, std::chrono::duration<double>(Clock::now() - update_start).count());
    if (atrem_ != nullptr) atrem_->AfterPolicyUpdate(agent_->updates());
    samples_consumed_ += n;
    critic_loss_ = stats.critic_loss;
    if (stats.actor_updated) actor_loss_ = stats.actor_loss;
    mean_q_ = stats.mean_q;
    RememberMetrics(stats.metrics);
    if (config_.replay().sampler() == config::ReplayConfig::PRIORITIZED) {
      priority_msg_.layout_hash(layout_.Hash());
      priority_msg_.learner_id(static_cast<uint32_t>(learner_id_));
      priority_msg_.seq_no(priority_seq_++);
      priority_msg_.keys(b.keys());
      priority_msg_.td_errors(stats.td_errors);
      auto sending = phases_.Time(kSendPriorities);
      if (!priorities_.Write(priority_msg_, 1s).ok()) ++unsent_priority_updates_;
    }
    if (agent_->updates() % config_.learner().publish_every_updates() == 0) PublishWeights();
  }

  // One bundle: the policy, and ATREM while it is trained online
  // (idl/wire.idl Weights).
  void PublishWeights() {
    auto publishing = phases_.Time(kPublish);
    weights_msg_.learner_id(static_cast<uint32_t>(learner_id_));
    weights_msg_.incarnation(incarnation_);
    weights_msg_.version(++version_);
    weights_msg_.learner_step(static_cast<uint64_t>(agent_->updates()));
    auto& parts = weights_msg_.parts();
    parts.resize(atrem_ != nullptr ? 2 : 1);
    parts[0].name("policy");
    parts[0].layout_hash(agent_->PolicyLayoutHash());
    agent_->ActorParameters(&parts[0].params());
    if (atrem_ != nullptr) {
      parts[1].name("atrem");
      parts[1].layout_hash(atrem_->network().LayoutHash());
      atrem_->network().FlatParametersInto(&parts[1].params());  // reuses the message's buffer
      weights_msg_.atrem_step(static_cast<uint64_t>(atrem_->steps()));
    }
    weights_msg_.publish_time_ns(util::WallNanos());
    if (key_.has_value()) key_->Sign(&weights_msg_);  // last: the signature covers all of it
    if (const util::Status st = weights_.Write(weights_msg_, 1s); !st.ok()) {
      ++unsent_weights_;
      if (st.code() != util::StatusCode::kCancelled) {
        spdlog::warn("learner: weights version {} not published: {}", version_, st.message());
      }
    }
  }

  // <run_dir>/checkpoint is always the newest (learner_checkpoint.h); a
  // failed save keeps the previous one and training goes on.
  void SaveCheckpoint() {
    auto saving = phases_.Time(kCheckpoint);
    if (const util::Status st = SaveLearnerCheckpoint(config_, *agent_, atrem_.get()); !st.ok()) {
      spdlog::error("learner: checkpoint failed: {}", st.message());
    }
  }

  // The latest value of every metric the agent has reported, in first-seen
  // order. Allocates only when a new name appears.
  void RememberMetrics(const MetricList& metrics) {
    for (const Metric& m : metrics) {
      auto it = agent_metrics_.begin();
      while (it != agent_metrics_.end() && it->first != m.name) ++it;
      if (it == agent_metrics_.end()) {
        agent_metrics_.emplace_back(m.name, m.value);
      } else {
        it->second = m.value;
      }
    }
  }

  // `window_s`: the seconds since the previous report (0 at the end).
  void Report(double updates_per_s, double busy, double window_s) {
    PublishCounters();
    const util::PhaseClock::Fractions time = phases_.Take(window_s);
    char json[1536];
    std::snprintf(
        json, sizeof json,
        "{\"updates\":%lld,\"updates_per_s\":%.1f,\"busy_fraction\":%.3f,\"samples_consumed\":%llu,"
        "\"weights_incarnation\":%llu,\"weights_version\":%llu,\"critic_loss\":%.5g,\"actor_loss\":%.5g,\"mean_q\":%."
        "5g,"
        "\"episodes\":%llu,\"episode_return\":%.3f,\"episode_cost\":%.3f,\"success_rate\":%.3f,"
        "\"collision_rate\":%.3f,\"out_of_bounds_rate\":%.3f,\"timeout_rate\":%.3f,\"mean_speed_mps\":%.3f,"
        "\"mean_episode_steps\":%.1f,"
        "\"rejected_batches\":%llu,\"rejected_episodes\":%llu,\"foreign_batches\":%llu,\"duplicate_episodes\":%llu,"
        "\"expired_requests\":%llu,\"unsent_priority_updates\":%llu,\"min_is_weight\":%.5g}",
        static_cast<long long>(agent_->updates()), updates_per_s, busy,
        static_cast<unsigned long long>(samples_consumed_), static_cast<unsigned long long>(incarnation_),
        static_cast<unsigned long long>(version_), critic_loss_, actor_loss_, mean_q_,
        static_cast<unsigned long long>(episodes_.total()), episodes_.Mean(&wire::EpisodeReport::episode_return),
        episodes_.Mean(&wire::EpisodeReport::episode_cost), episodes_.Rate(env::Outcome::kGoal),
        episodes_.Rate(env::Outcome::kCollision), episodes_.Rate(env::Outcome::kOutOfBounds),
        episodes_.Rate(env::Outcome::kTimeout), episodes_.MeanSpeed(), episodes_.MeanSteps(),
        static_cast<unsigned long long>(rejected_batches_), static_cast<unsigned long long>(rejected_episodes_),
        static_cast<unsigned long long>(batch_source_.refused()),
        static_cast<unsigned long long>(episode_sequence_.duplicates()),
        static_cast<unsigned long long>(expired_requests_), static_cast<unsigned long long>(unsent_priority_updates_),
        min_is_weight_);
    // The agent's own metrics go after the fixed fields, as
    // ,"name":value in the JSON and " name value" on the status line.
    std::string status_json(json);
    status_json.insert(status_json.size() - 1, phases_.Json(time));
    std::string agent_line;
    if (atrem_ != nullptr) AppendAtremReport(&status_json, &agent_line);
    for (const auto& [name, value] : agent_metrics_) {
      char number[64];
      // JSON has no NaN or infinity: a diverged metric shows as null.
      if (std::isfinite(value)) {
        std::snprintf(number, sizeof number, "%.5g", value);
      } else {
        std::snprintf(number, sizeof number, "null");
      }
      status_json.insert(status_json.size() - 1, ",\"" + name + "\":" + number);
      agent_line += " " + name + " " + number;
    }
    spdlog::info(
        "learner: updates/s {:.1f} busy {:.2f} updates {} weights v{} critic loss {:.4g} actor loss {:.4g} "
        "episodes {} return {:.1f} cost {:.2f} success {:.2f} collision {:.2f} out {:.2f} timeout {:.2f} "
        "speed {:.2f} m/s mean Q {:.3g}{}",
        updates_per_s, busy, agent_->updates(), version_, critic_loss_, actor_loss_, episodes_.total(),
        episodes_.Mean(&wire::EpisodeReport::episode_return), episodes_.Mean(&wire::EpisodeReport::episode_cost),
        episodes_.Rate(env::Outcome::kGoal), episodes_.Rate(env::Outcome::kCollision),
        episodes_.Rate(env::Outcome::kOutOfBounds), episodes_.Rate(env::Outcome::kTimeout), episodes_.MeanSpeed(),
        mean_q_, agent_line);
    if (window_s > 0) spdlog::info("learner: time {}", phases_.Summary(time));
    status_.Publish(status_json);
  }

  // ATREM's online training in the status (docs/PERCEPTION.md): steps,
  // samples, loss, progressive-validation RMSE beside constant velocity's,
  // and the share of the learner's wall time it took since the last report.
  void AppendAtremReport(std::string* json, std::string* line) {
    const AtremValidation v = atrem_->TakeValidation();
    if (v.samples > 0) last_validation_ = v;
    const double now_s = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
    const double busy_s = atrem_->train_seconds() + atrem_->validate_seconds();
    const double fraction = last_report_s_ > 0 ? (busy_s - last_atrem_busy_s_) / (now_s - last_report_s_) : 0.0;
    last_report_s_ = now_s;
    last_atrem_busy_s_ = busy_s;
    // JSON has no NaN: a diverged loss shows as a huge number, not as text
    // that breaks the status line.
    auto finite = [](double x) { return std::isfinite(x) ? x : 1e300; };
    const double loss = finite(atrem_->last_loss());
    const AtremDrift drift = atrem_->ProbeDrift();
    if (std::isfinite(drift.since_last_m)) last_drift_ = drift;
    char buf[640];
    std::snprintf(buf, sizeof buf,
                  ",\"atrem_steps\":%lld,\"atrem_samples\":%lld,\"atrem_buffered\":%d,\"atrem_loss\":%.5g,"
                  "\"atrem_rmse_m\":%.4g,\"atrem_cv_rmse_m\":%.4g,\"atrem_validated\":%lld,"
                  "\"atrem_time_fraction\":%.4f,\"rejected_atrem_samples\":%llu,\"atrem_drift_m\":%.4g,"
                  "\"atrem_drift_total_m\":%.4g",
                  static_cast<long long>(atrem_->steps()), static_cast<long long>(atrem_->samples_added()),
                  atrem_->buffered(), loss, finite(last_validation_.atrem_rmse_m), finite(last_validation_.cv_rmse_m),
                  static_cast<long long>(last_validation_.samples), fraction,
                  static_cast<unsigned long long>(rejected_atrem_samples_),
                  std::isfinite(last_drift_.since_last_m) ? last_drift_.since_last_m : 0.0,
                  std::isfinite(last_drift_.since_first_m) ? last_drift_.since_first_m : 0.0);
    json->insert(json->size() - 1, buf);
    char text[256];
    std::snprintf(text, sizeof text, " atrem steps %lld rmse %.2f m (cv %.2f m) time %.2f drift %.3f m (total %.2f m)",
                  static_cast<long long>(atrem_->steps()), last_validation_.atrem_rmse_m, last_validation_.cv_rmse_m,
                  fraction, std::isfinite(last_drift_.since_last_m) ? last_drift_.since_last_m : 0.0,
                  std::isfinite(last_drift_.since_first_m) ? last_drift_.since_first_m : 0.0);
    *line += text;
  }

  const config::Config config_;
  const int learner_id_;
  // Wall-clock microseconds at start: the first half of every published
  // bundle version (exact in a JSON double until the year 2255), and this
  // process's incarnation in its status. Declared before status_, which
  // reads it.
  const uint64_t incarnation_ = util::WallNanos() / 1000;
  const dds::TransitionLayout layout_;
  std::unique_ptr<Agent> agent_;
  const std::string checkpoint_dir_;
  dds::DdsContext* const dds_;  // not owned: outlives the service
  const util::StopToken stop_;
  std::optional<dds::WeightsKey> key_;  // transport.weights_key_file: sign every bundle
  dds::TypedWriter<wire::SampleRequest, wire::SampleRequestPubSubType> requests_;
  dds::TypedWriter<wire::PriorityUpdate, wire::PriorityUpdatePubSubType> priorities_;
  dds::TypedWriter<wire::Weights, wire::WeightsPubSubType> weights_;
  dds::StatusPublisher status_;
  dds::TypedReader<wire::SampleBatch, wire::SampleBatchPubSubType> batches_;
  dds::TypedReader<wire::EpisodeReport, wire::EpisodeReportPubSubType> episodes_reader_;
  EpisodeWindow episodes_;
  std::unique_ptr<AtremSamplesReader> atrem_samples_;  // perception.atrem with online training only
  std::unique_ptr<AtremOnline> atrem_;
  AtremDrift last_drift_;            // the latest probe drift with a value
  AtremValidation last_validation_;
  double last_report_s_ = 0, last_atrem_busy_s_ = 0;
  // Where Run's thread spends its wall time (status "time_*" fields).
  enum Phase : size_t { kUpdate, kWaitSamples, kSendPriorities, kPublish, kCheckpoint };
  util::PhaseClock phases_{{"update", "wait_samples", "send_priorities", "publish", "checkpoint"}};
  uint64_t rejected_atrem_samples_ = 0;
  // A request is answered as soon as the rate limiter allows (which can take
  // a while: min_size_to_sample); one that waits this long is re-issued, in
  // case it was lost with a replay restart.
  static constexpr auto kRequestTimeout = std::chrono::seconds(30);
  bool replay_present_ = false;
  std::map<uint64_t, Clock::time_point> outstanding_;
  uint64_t next_request_id_ = 1;
  BatchView batch_view_;                                       // the agent's view of the batch being trained on
  float min_is_weight_ = 1.0f;                                 // of the last prioritized batch trained on
  std::vector<std::pair<std::string, double>> agent_metrics_;  // name, latest value
  wire::Weights weights_msg_;
  wire::PriorityUpdate priority_msg_;
  util::RateLimitedLog reject_log_;
  uint64_t version_ = 0;
  uint64_t priority_seq_ = 0;
  uint64_t samples_consumed_ = 0;
  uint64_t rejected_batches_ = 0;
  uint64_t rejected_episodes_ = 0;
  // The replay server's writer of sample batches; a restarted server's new
  // writer takes over after 0.5 s of silence, and gets the answers refused
  // before that back (held_batches_: a refused answer is otherwise lost
  // until its request is re-issued after 30 s).
  dds::LoggedSourcePin batch_source_{"learner", "sample batch", "replay server", std::chrono::milliseconds(500)};
  dds::HeldSamples<wire::SampleBatch> held_batches_{config::kMaxRequestsInFlight};
  dds::WriterSequence episode_sequence_;                           // each actor writer's last episode seq_no
  uint64_t expired_requests_ = 0;
  uint64_t unsent_priority_updates_ = 0;
  uint64_t unsent_weights_ = 0;
  double critic_loss_ = 0, actor_loss_ = 0, mean_q_ = 0;
  mutable util::Mutex counters_mu_;
  LearnerCounters counters_ GUARDED_BY(counters_mu_);
};

LearnerService::LearnerService(const config::Config& config, int learner_id, std::unique_ptr<Agent> agent,
                               dds::DdsContext* dds, util::StopToken stop, metrics::Registry* metrics)
    : impl_(std::make_unique<Impl>(config, learner_id, std::move(agent), dds, std::move(stop), metrics)) {}

LearnerService::~LearnerService() = default;

int LearnerService::Run() { return impl_->Run(); }

LearnerCounters LearnerService::Counters() const { return impl_->Counters(); }

std::unique_ptr<Agent> MakeLearnerAgent(const config::Config& config) {
  const dds::TransitionLayout layout = policy::TransitionLayoutFor(config);
  return MakeAgent(config.agent(), layout.obs_dim, layout.act_dim);
}

int RunLearnerService(const config::Config& config, int learner_id, metrics::Registry* metrics) {
  dds::DdsContext dds(config.transport(), "learner-" + std::to_string(learner_id), dds::SecurityRole::kLearner);
  dds.WatchOwnShmPorts();  // a process cut off from later peers restarts (docs/QOS.md)
  LearnerService service(config, learner_id, MakeLearnerAgent(config), &dds, util::StopToken(), metrics);
  return service.Run();
}

}  // namespace dtd3::learner
