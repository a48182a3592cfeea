#include "common/eval/evaluator.h"

#include <google/protobuf/util/json_util.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/env/uav_env.h"
#include "common/env/vec_env.h"
#include "common/util/check.h"

namespace dtd3::eval {
namespace {

void RecordStep(const env::UavEnv& e, EpisodeTrace* trace) {
  trace->uav.push_back(e.uav().pos);
  for (size_t j = 0; j < e.threats().size(); ++j) trace->threats[j].push_back(e.threats()[j].pos);
}

void StartTrace(const env::UavEnv& e, uint64_t seed, int episode, EpisodeTrace* trace) {
  trace->seed = seed;
  trace->episode = episode;
  trace->goal = e.goal();
  trace->statics = e.static_obstacles();
  trace->threat_radius_m = e.config().threat().radius_m();
  trace->threats.assign(e.threats().size(), {});
  RecordStep(e, trace);
}

// Attaches the copies' ground truth to the policy for its lifetime.
class GroundTruthAttachment {
 public:
  GroundTruthAttachment(policy::BatchPolicy* policy, const std::vector<env::UavEnv>& envs) : policy_(policy) {
    policy_->AttachGroundTruth(envs.data(), static_cast<int>(envs.size()));
  }
  ~GroundTruthAttachment() { policy_->AttachGroundTruth(nullptr, 0); }
  GroundTruthAttachment(const GroundTruthAttachment&) = delete;
  GroundTruthAttachment& operator=(const GroundTruthAttachment&) = delete;

 private:
  policy::BatchPolicy* policy_;
};

}  // namespace

EvalResult Evaluate(const config::EnvConfig& env_config, policy::BatchPolicy* policy, const EvalOptions& options) {
  const int obs_dim = env::ObservationDim(env_config);
  DTD3_CHECK(policy->obs_dim() == obs_dim && policy->act_dim() == env::kActDim)
      << "policy " + policy->name() + " has obs_dim " + std::to_string(policy->obs_dim()) + ", act_dim " +
             std::to_string(policy->act_dim()) + "; the environment needs " + std::to_string(obs_dim) + ", " +
             std::to_string(env::kActDim);
  EvalResult result;
  result.episodes.resize(options.episodes);
  result.traces.resize(std::min(options.trace_episodes, options.episodes));
  const int k = std::max(1, std::min(options.num_envs, options.episodes));
  std::vector<env::UavEnv> envs(k, env::UavEnv(env_config));
  std::vector<int> episode_of(k, -1);  // episode played by copy i, -1 = idle
  std::vector<float> obs(k * obs_dim), batch_obs(k * obs_dim), actions(k * env::kActDim);
  std::vector<int> live;
  std::vector<const env::SensorFrame*> frames(k);
  std::vector<env::TrackEstimate> estimates(env::kDynamicSlots);
  const GroundTruthAttachment attachment(policy, envs);
  int next_episode = 0;
  std::chrono::steady_clock::duration policy_time{0};
  auto start = [&](int i) {
    if (next_episode >= options.episodes) {
      episode_of[i] = -1;
      return;
    }
    const int e = next_episode++;
    episode_of[i] = e;
    const uint64_t seed = env::MixSeed(options.seed, static_cast<uint64_t>(e));
    envs[i].Reset(seed, obs.data() + i * obs_dim);
    policy->BeginEpisode(i);
    if (e < static_cast<int>(result.traces.size())) StartTrace(envs[i], seed, e, &result.traces[e]);
  };
  for (int i = 0; i < k; ++i) start(i);
  while (true) {
    live.clear();
    for (int i = 0; i < k; ++i) {
      if (episode_of[i] >= 0) live.push_back(i);
    }
    if (live.empty()) break;
    // Gather the live copies into one contiguous batch: one policy call.
    for (size_t j = 0; j < live.size(); ++j) {
      std::copy_n(obs.data() + live[j] * obs_dim, obs_dim, batch_obs.data() + j * obs_dim);
      frames[j] = &envs[live[j]].sensor();
    }
    const auto t0 = std::chrono::steady_clock::now();
    policy->ObserveSensorFrames(frames.data(), static_cast<int>(live.size()));
    policy->ActCopies(batch_obs.data(), live.data(), static_cast<int>(live.size()), actions.data());
    policy_time += std::chrono::steady_clock::now() - t0;
    result.decisions += static_cast<int64_t>(live.size());
    for (size_t j = 0; j < live.size(); ++j) {
      const int e = episode_of[live[j]];
      if (e >= static_cast<int>(result.traces.size())) continue;
      const int n = policy->TrackEstimates(live[j], estimates.data(), static_cast<int>(estimates.size()));
      auto& kept = result.traces[e].estimates;
      if (n > 0 || !kept.empty()) kept.emplace_back(estimates.begin(), estimates.begin() + n);
    }
    for (size_t j = 0; j < live.size(); ++j) {
      const int i = live[j];
      const env::StepResult r = envs[i].Step(actions.data() + j * env::kActDim, obs.data() + i * obs_dim);
      const int e = episode_of[i];
      if (e < static_cast<int>(result.traces.size())) RecordStep(envs[i], &result.traces[e]);
      if (r.terminated || r.truncated) {
        result.episodes[e] = envs[i].metrics();
        if (e < static_cast<int>(result.traces.size())) result.traces[e].metrics = envs[i].metrics();
        start(i);
      }
    }
  }
  if (result.decisions > 0) {
    result.decision_ms =
        std::chrono::duration<double, std::milli>(policy_time).count() / static_cast<double>(result.decisions);
  }
  return result;
}

report::EvalReport Aggregate(const std::vector<env::EpisodeMetrics>& episodes) {
  report::EvalReport r;
  const int n = static_cast<int>(episodes.size());
  int goal = 0, collision = 0, oob = 0, timeout = 0;
  double flight = 0, traj = 0, energy = 0, cost = 0, ret = 0, gap = 0;
  int gaps = 0;  // episodes with an obstacle or threat to measure a gap to
  for (const auto& m : episodes) {
    switch (m.outcome) {
      case env::Outcome::kGoal:
        ++goal;
        flight += m.flight_time_s;
        traj += m.trajectory_m;
        energy += m.energy;
        break;
      case env::Outcome::kCollision:
        ++collision;
        break;
      case env::Outcome::kOutOfBounds:
        ++oob;
        break;
      case env::Outcome::kTimeout:
        ++timeout;
        break;
      case env::Outcome::kRunning:
        break;
    }
    cost += m.episode_cost;
    ret += m.episode_return;
    if (std::isfinite(m.min_gap_m)) {
      gap += m.min_gap_m;
      ++gaps;
    }
  }
  const double dn = n > 0 ? n : 1;
  r.set_episodes(n);
  r.set_success_rate(goal / dn);
  r.set_collision_rate(collision / dn);
  r.set_out_of_bounds_rate(oob / dn);
  r.set_timeout_rate(timeout / dn);
  r.set_flight_time_s(goal ? flight / goal : 0.0);
  r.set_trajectory_m(goal ? traj / goal : 0.0);
  r.set_energy(goal ? energy / goal : 0.0);
  r.set_mean_cost(cost / dn);
  r.set_mean_return(ret / dn);
  if (gaps > 0) r.set_mean_min_gap_m(gap / gaps);  // unset (JSON null) when no episode had a gap
  return r;
}

std::string ReportToJson(const report::EvalReport& report) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  google::protobuf::util::MessageToJsonString(report, &out, options);
  // An unset mean_min_gap_m (no episode had an obstacle or threat) prints
  // as null, not as the default 0, which would read as a collision.
  if (!report.has_mean_min_gap_m()) {
    const std::string zero = "\"mean_min_gap_m\": 0";
    if (const size_t at = out.find(zero); at != std::string::npos)
      out.replace(at, zero.size(), "\"mean_min_gap_m\": null");
  }
  return out;
}

std::string ReportToMarkdown(const report::EvalReport& r) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "| scenario | policy | episodes | success | collision | out of bounds | timeout | flight time (s) | "
                "trajectory (m) | energy | mean cost |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|\n"
                "| %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f | %.2f |\n",
                r.scenario().c_str(), r.policy().c_str(), r.episodes(), r.success_rate(), r.collision_rate(),
                r.out_of_bounds_rate(), r.timeout_rate(), r.flight_time_s(), r.trajectory_m(), r.energy(),
                r.mean_cost());
  return buf;
}

std::string EpisodesToCsv(const std::vector<env::EpisodeMetrics>& episodes) {
  std::string out = "episode,outcome,steps,cost,min_gap_m,return,flight_time_s\n";
  char row[256];
  for (size_t e = 0; e < episodes.size(); ++e) {
    const env::EpisodeMetrics& m = episodes[e];
    std::snprintf(row, sizeof row, "%zu,%s,%d,%.0f,%.3f,%.3f,%.2f\n", e, env::OutcomeName(m.outcome), m.steps,
                  m.episode_cost, m.min_gap_m, m.episode_return, m.flight_time_s);
    out += row;
  }
  return out;
}

}  // namespace dtd3::eval
