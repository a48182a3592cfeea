// dtd3 bench perception: per env step on s3d5 (5 threats) for K = 1, 16, 64
// copies, in one process on one core:
//   sim_us        VecEnv::Step alone (with final observations and frames);
//   filter_us     PerceptionPipeline::Process (pag_kf on, atrem off), the
//                 rows fed as the rollout worker feeds them;
//   tick_us       a whole RolloutWorker::Tick with that pipeline and the
//                 learned policy network at agent.hidden (simulator +
//                 perception + one batched forward + records);
//   tick_raw_us   the same tick with both switches off (the reference,
//                 measured in the same run), and the ratio tick / tick_raw;
//   atrem_us      with perception.atrem on as well (untrained weights: the
//                 cost does not depend on them), the AtremTrackPredictor::
//                 Predict calls alone (history + one forward per tick);
//   atrem_gflops  their FLOP rate: tracks x AtremInference::FlopsPerTrack
//                 (0.63 MFLOP at the defaults, the formula is in
//                 atrem_inference.h) over their time; atrem_sgemm_fraction,
//                 that rate over sgemm_gflops, a plain [256 x 256] x
//                 [256 x 256] sgemm on the same OpenBLAS
//                 (learner::SgemmGflops) measured in the same run (k = 0);
//   tick_atrem_us the whole tick with ATREM on (simulator + PAG-KF pipeline
//                 + ATREM + policy forward + records), its env steps/s, and
//                 flop_limit_env_steps_per_s = sgemm rate / (ATREM FLOPs
//                 per env step), the rate at which ATREM alone would use
//                 every FLOP of sgemm; tick_atrem_over_limit is the ratio.
// One JSON line per (K, metric).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <vector>

#include "actor/rollout_worker.h"
#include "app/bench/benches.h"
#include "common/env/vec_env.h"
#include "common/nn/policy.h"
#include "common/perception/atrem_inference.h"
#include "common/perception/atrem_track_predictor.h"
#include "common/perception/perception_pipeline.h"
#include "common/perception/vec_env_pipeline_driver.h"
#include "common/policy/network_policy.h"
#include "common/policy/policy_head.h"
#include "common/policy/state_dim.h"
#include "learner/learner_bench.h"

namespace dtd3::bench {
namespace {

using Clock = std::chrono::steady_clock;

void Line(std::ostream& out, int k, const char* metric, double value, const char* unit) {
  char buf[192];
  std::snprintf(buf, sizeof buf,
                "{\"bench\": \"perception\", \"metric\": \"%s\", \"k\": %d, \"value\": %.4g, \"unit\": \"%s\"}", metric,
                k, value, unit);
  out << buf << '\n';
  out.flush();
}

// Microseconds per env step of the filter alone: the simulator runs, only
// the pipeline calls are timed.
double FilterMicros(const config::Config& cfg, int k, double seconds) {
  env::VecEnv vec(cfg.env(), k, 7);
  perception::PerceptionPipeline pipeline(cfg, k);
  perception::VecEnvPipelineDriver driver(&vec, &pipeline);
  std::vector<float> actions(k * env::kActDim, 0.7f);
  driver.Reset();
  Clock::duration filter{0};
  long long steps = 0;
  const Clock::time_point start = Clock::now();
  for (int tick = 0; std::chrono::duration<double>(Clock::now() - start).count() < seconds; ++tick) {
    for (int i = 0; i < k; ++i) actions[2 * i + 1] = (tick / 20 + i) % 2 ? 0.4f : -0.4f;
    driver.Step(actions.data());
    const Clock::time_point t0 = Clock::now();
    driver.Process();
    filter += Clock::now() - t0;
    steps += k;
  }
  return std::chrono::duration<double, std::micro>(filter).count() / static_cast<double>(steps);
}

double SimMicros(const config::Config& cfg, int k, double seconds) {
  env::VecEnv vec(cfg.env(), k, 7);
  const int od = vec.obs_dim();
  std::vector<float> obs(k * od), final_obs(k * od), actions(k * env::kActDim, 0.7f);
  std::vector<env::StepResult> results(k);
  std::vector<env::SensorFrame> final_frames(k);
  vec.Reset(obs.data());
  long long steps = 0;
  const Clock::time_point start = Clock::now();
  double elapsed = 0;
  for (int tick = 0; elapsed < seconds; ++tick) {
    for (int i = 0; i < k; ++i) actions[2 * i + 1] = (tick / 20 + i) % 2 ? 0.4f : -0.4f;
    vec.Step(actions.data(), obs.data(), final_obs.data(), results.data(), nullptr, final_frames.data());
    steps += k;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return elapsed * 1e6 / static_cast<double>(steps);
}

// AtremTrackPredictor with its Predict calls timed.
class TimedAtrem final : public perception::TrackPredictor {
 public:
  explicit TimedAtrem(const config::Config& cfg)
      : atrem_(perception::AtremShape::FromConfig(cfg.perception(), cfg.env()), 1) {}
  void Predict(const perception::PredictorTrack* tracks, int n, perception::TrackPrediction* out) override {
    const Clock::time_point t0 = Clock::now();
    atrem_.Predict(tracks, n, out);
    time += Clock::now() - t0;
    this->tracks += n;
  }
  void Clear() {
    time = Clock::duration{0};
    tracks = 0;
  }
  Clock::duration time{0};
  long long tracks = 0;

 private:
  perception::AtremTrackPredictor atrem_;
};

// A whole actor tick: simulator + pipeline + policy forward + records; with
// perception.atrem on, `atrem` is the pipeline's predictor.
// `steps`, if given, receives the env steps timed.
double TickMicros(const config::Config& cfg, int k, double seconds, TimedAtrem* atrem = nullptr,
                  int64_t* steps = nullptr) {
  nn::PolicyNetwork network(policy::PolicyStateDim(cfg), env::kActDim, cfg.agent().hidden(), 3,
                            nn::PolicyHead::kDeterministic, policy::NetworkKindFor(cfg.agent()));
  policy::NetworkPolicy policy(&network, "bench");
  const auto pipeline = perception::MakeObservationPipeline(cfg, k, atrem);
  config::ActorConfig actor = cfg.actor();
  actor.set_num_envs(k);
  actor.set_warmup_steps(0);
  actor.set_threat_curriculum_steps(0);
  actor::RolloutWorker worker(cfg.env(), actor, &policy, pipeline.get(), cfg.agent().n_step(), cfg.agent().gamma());
  std::vector<float> data;
  std::vector<uint8_t> flags;
  for (int t = 0; t < 50; ++t) worker.Tick();  // warm-up
  worker.TakeBatch(worker.pending(), &data, &flags);
  if (atrem) atrem->Clear();
  const int64_t first = worker.env_steps();
  const Clock::time_point start = Clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    worker.Tick();
    if (worker.pending() >= 1024) worker.TakeBatch(worker.pending(), &data, &flags);
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  if (steps) *steps = worker.env_steps() - first;
  return elapsed * 1e6 / static_cast<double>(worker.env_steps() - first);
}

}  // namespace

int RunPerceptionBench(const config::Config& base, std::ostream& out, double seconds_per_case) {
  nn::SetTorchThreads(1);
  config::Config cfg = base;
  cfg.mutable_env()->set_static_obstacles(3);
  cfg.mutable_env()->set_dynamic_obstacles(5);
  cfg.mutable_perception()->set_pag_kf(true);
  cfg.mutable_perception()->set_atrem(false);
  config::Config raw = cfg;
  raw.mutable_perception()->set_pag_kf(false);
  config::Config with_atrem = cfg;
  with_atrem.mutable_perception()->set_atrem(true);
  const double flops_per_track =
      perception::AtremInference::FlopsPerTrack(perception::AtremShape::FromConfig(cfg.perception(), cfg.env()));
  const double sgemm = learner::SgemmGflops(256, 256, 256, seconds_per_case).wall;
  Line(out, 0, "sgemm_gflops", sgemm, "GFLOP/s");
  for (const int k : {1, 16, 64}) {
    const double sim = SimMicros(cfg, k, seconds_per_case);
    const double filter = FilterMicros(cfg, k, seconds_per_case);
    const double tick = TickMicros(cfg, k, seconds_per_case);
    const double tick_raw = TickMicros(raw, k, seconds_per_case);
    Line(out, k, "sim_us", sim, "us/env step");
    Line(out, k, "filter_us", filter, "us/env step");
    Line(out, k, "tick_us", tick, "us/env step");
    Line(out, k, "tick_env_steps_per_s", 1e6 / tick, "env steps/s");
    Line(out, k, "tick_raw_us", tick_raw, "us/env step");
    Line(out, k, "tick_over_raw", tick / tick_raw, "ratio");
    TimedAtrem atrem(with_atrem);
    int64_t steps = 0;
    const double tick_atrem = TickMicros(with_atrem, k, seconds_per_case, &atrem, &steps);
    const double env_steps = static_cast<double>(steps);
    const double atrem_s = std::chrono::duration<double>(atrem.time).count();
    const double tracks_per_step = static_cast<double>(atrem.tracks) / env_steps;
    const double gflops = static_cast<double>(atrem.tracks) * flops_per_track / atrem_s / 1e9;
    const double limit = sgemm * 1e9 / (flops_per_track * tracks_per_step);
    Line(out, k, "atrem_us", atrem_s * 1e6 / env_steps, "us/env step");
    Line(out, k, "atrem_tracks_per_env_step", tracks_per_step, "tracks");
    Line(out, k, "atrem_gflops", gflops, "GFLOP/s");
    Line(out, k, "atrem_sgemm_fraction", gflops / sgemm, "ratio");
    Line(out, k, "tick_atrem_us", tick_atrem, "us/env step");
    Line(out, k, "tick_atrem_env_steps_per_s", 1e6 / tick_atrem, "env steps/s");
    Line(out, k, "flop_limit_env_steps_per_s", limit, "env steps/s");
    Line(out, k, "tick_atrem_over_limit", 1e6 / tick_atrem / limit, "ratio");
  }
  return 0;
}

}  // namespace dtd3::bench
