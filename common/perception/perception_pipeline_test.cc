#include "common/perception/perception_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "common/env/rng.h"
#include "common/perception/perception_test_util.h"

namespace dtd3::perception {
namespace {

using testing::S3d5Config;

// Feeds one copy's stream of (observation, frame) rows.
class OneCopy {
 public:
  explicit OneCopy(ObservationPipeline* pipeline, int copy = 0) : pipeline_(pipeline), copy_(copy) {}
  void Row(const float* obs, const env::SensorFrame& frame, bool start, float* state) {
    const env::SensorFrame* f = &frame;
    const uint8_t s = start ? 1 : 0;
    pipeline_->Process({1, &copy_, obs, &f, &s}, state);
  }

 private:
  ObservationPipeline* pipeline_;
  int copy_;
};

// A UAV flying at the goal with a weave, as in the filter tests.
void Fly(env::UavEnv* env, float* obs) {
  const env::Vec2 to_goal = env->goal() - env->uav().pos;
  const double weave = 0.6 * std::sin(0.15 * env->step_count());
  const double err = env::WrapAngle(std::atan2(to_goal.y, to_goal.x) + weave - env->uav().heading_rad);
  const float action[2] = {1.0f, static_cast<float>(std::clamp(2.0 * err, -1.0, 1.0))};
  env->Step(action, obs);
}

TEST(PerceptionPipelineTest, BothSwitchesOffGiveTheRawObservation) {
  for (const auto observation : {"PAPER", "WITH_HEADING_AND_RADII"}) {
    const config::Config c = S3d5Config({std::string("env.observation=") + observation});
    const int d = env::ObservationDim(c.env());
    ASSERT_EQ(policy::PolicyStateDim(c), d);
    PerceptionPipeline pipeline(c);
    EXPECT_EQ(pipeline.state_dim(), d);
    EXPECT_NE(dynamic_cast<IdentityPipeline*>(MakeObservationPipeline(c).get()), nullptr);
    env::UavEnv env(c.env());
    std::vector<float> obs(d), state(d);
    OneCopy feed(&pipeline);
    int rows = 0;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      env.Reset(seed, obs.data());
      feed.Row(obs.data(), env.sensor(), true, state.data());
      EXPECT_EQ(state, obs);
      while (!env.done()) {
        Fly(&env, obs.data());
        feed.Row(obs.data(), env.sensor(), false, state.data());
        ASSERT_EQ(state, obs) << observation << " seed " << seed;
        ++rows;
      }
    }
    EXPECT_GT(rows, 30);
  }
}

// Every field of the pag_kf state against docs/PERCEPTION.md, recomputed
// from a TrackBank of our own fed the same frames. Three threats, so two
// slots are empty.
TEST(PerceptionPipelineTest, PagKfStateLayoutIsExactlyAsDocumented) {
  for (const auto observation : {"PAPER", "WITH_HEADING_AND_RADII", "EGOCENTRIC"}) {
    const config::Config c = S3d5Config(
        {std::string("env.observation=") + observation, "env.dynamic_obstacles=3", "perception.pag_kf=true"});
    const int d = env::ObservationDim(c.env());
    ASSERT_EQ(policy::PolicyStateDim(c), d + 15);
    const auto pipeline_ptr = MakeObservationPipeline(c);
    ObservationPipeline& pipeline = *pipeline_ptr;
    ASSERT_EQ(pipeline.state_dim(), d + 15);
    TrackBank reference(PagKfParams::FromConfig(c.perception().filter(), c.env()));
    const FusionParams fusion = FusionParams::FromConfig(c.perception().fusion());
    const double arena = c.env().arena_size_m(), sentinel = c.env().sentinel();
    env::UavEnv env(c.env());
    std::vector<float> obs(d), state(d + 15);
    OneCopy feed(&pipeline);
    int rows = 0;
    for (uint64_t seed = 11; seed <= 13; ++seed) {
      env.Reset(seed, obs.data());
      reference.Reset();
      for (bool start = true; start || !env.done(); start = false) {
        if (!start) Fly(&env, obs.data());
        const env::SensorFrame& frame = env.sensor();
        feed.Row(obs.data(), frame, start, state.data());
        reference.Step(frame.tracks);
        ASSERT_EQ(reference.size(), 3);
        std::vector<int> order(reference.size());
        std::iota(order.begin(), order.end(), 0);
        const auto dist = [&](int s) { return env::Norm(reference.filter(s).position() - frame.uav_pos); };
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist(a) < dist(b); });
        // [0, 15): as the raw observation.
        for (int i = 0; i < env::kObsDynamic; ++i) ASSERT_EQ(state[i], obs[i]) << i;
        // [15, 25): filtered threat positions relative to the UAV / arena, nearest first.
        for (int k = 0; k < 5; ++k) {
          const float* slot = &state[env::kObsDynamic + 2 * k];
          if (k < 3) {
            const env::Vec2 r = reference.filter(order[k]).position() - frame.uav_pos;
            ASSERT_NEAR(slot[0], r.x / arena, 1e-6) << k;
            ASSERT_NEAR(slot[1], r.y / arena, 1e-6) << k;
          } else {
            ASSERT_EQ(slot[0], static_cast<float>(sentinel));
            ASSERT_EQ(slot[1], static_cast<float>(sentinel));
          }
        }
        // [25, 29): the nearest's filtered velocity / v_max, acceleration / u_max.
        const PagKalmanFilter& nearest = reference.filter(order[0]);
        ASSERT_NEAR(state[25], nearest.velocity().x / c.env().v_max_mps(), 1e-6);
        ASSERT_NEAR(state[26], nearest.velocity().y / c.env().v_max_mps(), 1e-6);
        ASSERT_NEAR(state[27], nearest.acceleration().x / c.env().u_max_mps2(), 1e-6);
        ASSERT_NEAR(state[28], nearest.acceleration().y / c.env().u_max_mps2(), 1e-6);
        // [29, D): unchanged, except EGOCENTRIC's body-frame threat slots
        // [47, 72): the same filters, in the same order, seen from the UAV's
        // heading: unit bearing, proximity of the surface, filtered velocity
        // minus the UAV's / v_max; all 0 for an empty slot.
        const bool ego = std::string(observation) == "EGOCENTRIC";
        const int unchanged_end = ego ? env::kObsEgoDynamic : d;
        for (int i = env::kObsHeading; i < unchanged_end; ++i) ASSERT_EQ(state[i], obs[i]) << i;
        if (ego) {
          const double ch = std::cos(frame.uav_heading_rad), sh = std::sin(frame.uav_heading_rad);
          const auto body = [&](env::Vec2 w) { return env::Vec2{ch * w.x + sh * w.y, -sh * w.x + ch * w.y}; };
          for (int k = 0; k < 5; ++k) {
            const float* slot = &state[env::kObsEgoDynamic + 5 * k];
            if (k >= 3) {
              for (int i = 0; i < 5; ++i) ASSERT_EQ(slot[i], 0.0f) << k;
              continue;
            }
            const PagKalmanFilter& f = reference.filter(order[k]);
            const env::Vec2 r = f.position() - frame.uav_pos;
            const env::Vec2 bearing = body((1.0 / env::Norm(r)) * r);
            const double gap = std::max(env::Norm(r) - c.env().threat().radius_m() - c.env().uav_radius_m(), 0.0);
            const env::Vec2 rel_vel = body((1.0 / c.env().v_max_mps()) * (f.velocity() - frame.uav_vel));
            ASSERT_NEAR(slot[0], bearing.x, 1e-6) << k;
            ASSERT_NEAR(slot[1], bearing.y, 1e-6) << k;
            ASSERT_NEAR(slot[2], std::exp(-gap / 10.0), 1e-6) << k;
            ASSERT_NEAR(slot[3], rel_vel.x, 1e-6) << k;
            ASSERT_NEAR(slot[4], rel_vel.y, 1e-6) << k;
          }
        }
        // [D, D + 10): the filter's extrapolation h steps ahead, relative to
        // the UAV now / arena; [D + 10, D + 15): its confidence.
        for (int k = 0; k < 5; ++k) {
          if (k < 3) {
            const Extrapolation e = FilterExtrapolation(reference.filter(order[k]), fusion);
            ASSERT_NEAR(state[d + 2 * k], (e.position.x - frame.uav_pos.x) / arena, 1e-6) << k;
            ASSERT_NEAR(state[d + 2 * k + 1], (e.position.y - frame.uav_pos.y) / arena, 1e-6) << k;
            ASSERT_NEAR(state[d + 10 + k], e.confidence, 1e-6) << k;
            ASSERT_GT(state[d + 10 + k], 0.0f);
            ASSERT_LE(state[d + 10 + k], 1.0f);
          } else {
            ASSERT_EQ(state[d + 2 * k], static_cast<float>(sentinel));
            ASSERT_EQ(state[d + 2 * k + 1], static_cast<float>(sentinel));
            ASSERT_EQ(state[d + 10 + k], 0.0f);
          }
        }
        // What the renderer draws is what the state was built from: each
        // track's filter position and its extrapolation, by track.
        std::array<env::TrackEstimate, 5> beliefs;
        ASSERT_EQ(pipeline.TrackEstimates(0, beliefs.data(), 5), 3);
        for (int s = 0; s < 3; ++s) {
          const Extrapolation e = FilterExtrapolation(reference.filter(s), fusion);
          ASSERT_EQ(beliefs[s].track_id, reference.track_id(s));
          ASSERT_NEAR(beliefs[s].estimate.x, reference.filter(s).position().x, 1e-9);
          ASSERT_NEAR(beliefs[s].estimate.y, reference.filter(s).position().y, 1e-9);
          ASSERT_TRUE(beliefs[s].has_prediction);
          ASSERT_NEAR(beliefs[s].predicted.x, e.position.x, 1e-9);
          ASSERT_NEAR(beliefs[s].predicted.y, e.position.y, 1e-9);
          ASSERT_NEAR(beliefs[s].confidence, e.confidence, 1e-9);
        }
        ASSERT_EQ(pipeline.TrackEstimates(0, beliefs.data(), 2), 2);
        ASSERT_EQ(pipeline.TrackEstimates(1, beliefs.data(), 5), 0);  // never seen
        ++rows;
      }
    }
    EXPECT_GT(rows, 30);
  }
}

// Two threats on crossing paths, seen from a UAV at the origin: track 7
// starts near and flies out, track 3 far and flies in, so they swap
// distance order halfway; the reports are listed nearest first. Each filter
// keeps following its own id, and the state's slots follow the estimates'
// distance order.
TEST(PerceptionPipelineTest, TrackIdentityHoldsWhenThreatsSwapDistanceOrder) {
  const config::Config c = S3d5Config({"env.observation=PAPER", "perception.pag_kf=true"});
  PerceptionPipeline pipeline(c);
  const double arena = c.env().arena_size_m();
  const int d = env::kObsDim;
  const auto pos7 = [](int t) { return env::Vec2{10.0 + 0.75 * t, 5.0}; };
  const auto pos3 = [](int t) { return env::Vec2{40.0 - 0.75 * t, 6.0}; };
  env::Rng rng(3);
  env::SensorFrame frame;
  std::vector<float> obs(d, 0.0f), state(d + 15);
  OneCopy feed(&pipeline, 2);
  bool swapped = false;
  for (int t = 0; t <= 40; ++t) {
    frame.tracks = {{7, pos7(t), false}, {3, pos3(t), false}};
    for (auto& r : frame.tracks) r.pos = {r.pos.x + 0.3 * rng.Normal(), r.pos.y + 0.3 * rng.Normal()};
    std::sort(frame.tracks.begin(), frame.tracks.end(),
              [](const env::TrackReport& a, const env::TrackReport& b) { return env::Norm(a.pos) < env::Norm(b.pos); });
    swapped = swapped || frame.tracks[0].track_id == 3;
    feed.Row(obs.data(), frame, t == 0, state.data());
    if (t < 3) continue;
    const TrackBank& bank = pipeline.bank(2);
    ASSERT_EQ(bank.size(), 2);
    EXPECT_LT(env::Norm(bank.Find(7)->position() - pos7(t)), 1.0) << "t " << t;
    EXPECT_LT(env::Norm(bank.Find(3)->position() - pos3(t)), 1.0) << "t " << t;
    const PagKalmanFilter* near = bank.Find(7);
    const PagKalmanFilter* far = bank.Find(3);
    if (env::Norm(near->position()) > env::Norm(far->position())) std::swap(near, far);
    EXPECT_NEAR(state[env::kObsDynamic], near->position().x / arena, 1e-6) << "t " << t;
    EXPECT_NEAR(state[env::kObsDynamic + 2], far->position().x / arena, 1e-6) << "t " << t;
    // The future block's slot 0 is the same track, 4 steps (2 s) on.
    EXPECT_NEAR(state[d], near->PredictAhead(4).position().x / arena, 1e-6) << "t " << t;
  }
  EXPECT_TRUE(swapped);
}

// Outlier bursts (probability 0.3 on steps [8, 20) of every episode) on s3d5
// tracks from the simulator: the state's threat positions are closer to the
// truth than the raw observation's. Error of a slot = distance from the
// position it shows to the nearest true threat (the slots carry no ids; the
// same measure for both). Measured over 1715 burst slots: position RMSE raw
// 5.68 m, state 1.66 m (0.29 of raw); the nearest threat's velocity raw
// 15.6 m/s (finite differences of outliers), state 0.71 m/s.
TEST(PerceptionPipelineTest, StateDuringOutlierBurstsIsCloserToTheTruthThanTheRawObservation) {
  const config::Config c = S3d5Config({"perception.pag_kf=true"});
  const auto episodes = testing::RecordEpisodes(c.env(), 30, 1);
  const env::SensorParams normal = env::SensorParams::FromConfig(c.env());
  env::SensorParams burst = normal;
  burst.outlier_prob = 0.3;
  const auto in_burst = [](int t) { return t >= 8 && t < 20; };
  const int d = env::ObservationDim(c.env());
  const double arena = c.env().arena_size_m();
  PerceptionPipeline pipeline(c);
  OneCopy feed(&pipeline);
  std::vector<float> obs(d), state(d + 15);
  env::ObservationHistory history;
  env::Rng rng(17);
  double raw_se = 0, state_se = 0, raw_vel_se = 0, state_vel_se = 0;
  int n = 0, nv = 0;
  for (const auto& ep : episodes) {
    const auto frames = testing::Resample(
        ep, [&](int t) { return in_burst(t) ? burst : normal; }, [&](int t) { return ep.steps[t].frame.storm; }, &rng);
    history.Reset(static_cast<int>(ep.steps[0].threats.size()));
    for (size_t t = 0; t < frames.size(); ++t) {
      env::BuildObservation(c.env(), ep.goal, frames[t], &history, obs.data());
      feed.Row(obs.data(), frames[t], t == 0, state.data());
      if (!in_burst(static_cast<int>(t))) continue;
      const auto& truth = ep.steps[t].threats;
      const auto error2 = [&](const float* slot) {
        const env::Vec2 p = frames[t].uav_pos + arena * env::Vec2{slot[0], slot[1]};
        double best = 1e300;
        for (const env::Threat& th : truth) best = std::min(best, testing::SquaredError(p, th.pos));
        return best;
      };
      for (int k = 0; k < static_cast<int>(truth.size()); ++k) {
        raw_se += error2(&obs[env::kObsDynamic + 2 * k]);
        state_se += error2(&state[env::kObsDynamic + 2 * k]);
        ++n;
      }
      // The nearest threat's velocity: against the true threat nearest to the shown position.
      const auto vel_error2 = [&](const float* pos_slot, const float* vel) {
        const env::Vec2 p = frames[t].uav_pos + arena * env::Vec2{pos_slot[0], pos_slot[1]};
        const env::Threat* best = &truth[0];
        for (const env::Threat& th : truth) {
          if (testing::SquaredError(p, th.pos) < testing::SquaredError(p, best->pos)) best = &th;
        }
        return testing::SquaredError(c.env().v_max_mps() * env::Vec2{vel[0], vel[1]}, best->vel);
      };
      raw_vel_se += vel_error2(&obs[env::kObsDynamic], &obs[env::kObsNearestVelAcc]);
      state_vel_se += vel_error2(&state[env::kObsDynamic], &state[env::kObsNearestVelAcc]);
      ++nv;
    }
  }
  const double raw = std::sqrt(raw_se / n), filtered = std::sqrt(state_se / n);
  const double raw_vel = std::sqrt(raw_vel_se / nv), filtered_vel = std::sqrt(state_vel_se / nv);
  std::printf(
      "burst steps: %d slots, position RMSE raw %.3f m, state %.3f m (ratio %.3f); nearest velocity RMSE "
      "raw %.3f m/s, state %.3f m/s\n",
      n, raw, filtered, filtered / raw, raw_vel, filtered_vel);
  ASSERT_GT(n, 1000);
  EXPECT_LT(filtered, 0.45 * raw);
  EXPECT_LT(filtered_vel, 0.15 * raw_vel);
}

// Copies are independent, in any row order, and an episode start forgets
// the copy's tracks.
TEST(PerceptionPipelineTest, CopiesAreIndependentAndAnEpisodeStartForgetsTheTracks) {
  const config::Config c = S3d5Config({"perception.pag_kf=true"});
  const int d = env::ObservationDim(c.env()), sd = d + 15;
  std::vector<env::UavEnv> envs(2, env::UavEnv(c.env()));
  std::vector<float> obs(2 * d), together(2 * sd), alone(sd);
  PerceptionPipeline both(c, 2);
  std::vector<PerceptionPipeline> singles(2, PerceptionPipeline(c));
  for (int i = 0; i < 2; ++i) envs[i].Reset(40 + i, &obs[i * d]);
  for (int t = 0; t < 60; ++t) {
    if (t > 0) {
      for (int i = 0; i < 2; ++i) {
        Fly(&envs[i], &obs[i * d]);
        if (envs[i].done()) envs[i].Reset(50 + t, &obs[i * d]);
      }
    }
    // Rows in the order copy 1, copy 0.
    const int copies[2] = {1, 0};
    std::vector<float> rows_obs(2 * d);
    std::copy_n(&obs[d], d, rows_obs.begin());
    std::copy_n(&obs[0], d, rows_obs.begin() + d);
    const env::SensorFrame* frames[2] = {&envs[1].sensor(), &envs[0].sensor()};
    const uint8_t starts[2] = {envs[1].step_count() == 0, envs[0].step_count() == 0};
    both.Process({2, copies, rows_obs.data(), frames, starts}, together.data());
    for (int j = 0; j < 2; ++j) {
      OneCopy(&singles[copies[j]]).Row(&rows_obs[j * d], *frames[j], starts[j], alone.data());
      for (int f = 0; f < sd; ++f) ASSERT_EQ(together[j * sd + f], alone[f]) << "t " << t << " row " << j;
    }
  }
  // A start forgets: the bank holds only this frame's tracks, each just started.
  OneCopy(&both, 0).Row(&obs[0], envs[0].sensor(), true, alone.data());
  EXPECT_EQ(both.bank(0).size(), static_cast<int>(envs[0].sensor().tracks.size()));
  EXPECT_EQ(env::Norm(both.bank(0).filter(0).velocity()), 0.0);  // a new track starts at rest
}

// The ATREM seam: one Predict call per Process over every track of every
// row, its prediction fused with the filter (confidence 1: exactly p_net).
class FixedOffsetPredictor : public TrackPredictor {
 public:
  void Predict(const PredictorTrack* tracks, int n, TrackPrediction* out) override {
    ++calls;
    last_n = n;
    for (int i = 0; i < n; ++i) {
      EXPECT_NE(tracks[i].filter, nullptr);
      EXPECT_NE(tracks[i].report, nullptr);  // the simulator reports every threat
      out[i].position = tracks[i].filter->position() + env::Vec2{3.0, -2.0};
      out[i].confidence = 1.0;
    }
  }
  int calls = 0;
  int last_n = 0;
};

// A test predictor stands in for ATREM; the switches are set after loading.
TEST(PerceptionPipelineTest, APredictorEntersThroughOneCallPerTickAndIsFused) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  for (const bool pag_kf : {true, false}) {
    config::Config c = S3d5Config();
    c.mutable_perception()->set_pag_kf(pag_kf);
    c.mutable_perception()->set_atrem(true);
    ASSERT_EQ(policy::PolicyStateDim(c), env::ObservationDim(c.env()) + 15);
    EXPECT_DEATH(PerceptionPipeline{c}, "check failed");  // atrem without a predictor
    FixedOffsetPredictor predictor;
    EXPECT_DEATH(PerceptionPipeline(S3d5Config({"perception.pag_kf=true"}), 1, &predictor), "check failed");
    PerceptionPipeline pipeline(c, 3, &predictor);
    const int d = env::ObservationDim(c.env()), sd = d + 15, k = 3;
    const double arena = c.env().arena_size_m();
    std::vector<env::UavEnv> envs(k, env::UavEnv(c.env()));
    std::vector<float> obs(k * d), states(k * sd);
    for (int i = 0; i < k; ++i) envs[i].Reset(70 + i, &obs[i * d]);
    const int copies[k] = {0, 1, 2};
    for (int t = 0; t < 10; ++t) {
      if (t > 0) {
        for (int i = 0; i < k; ++i) Fly(&envs[i], &obs[i * d]);
      }
      const env::SensorFrame* frames[k] = {&envs[0].sensor(), &envs[1].sensor(), &envs[2].sensor()};
      const uint8_t starts[k] = {t == 0, t == 0, t == 0};
      pipeline.Process({k, copies, obs.data(), frames, starts}, states.data());
      EXPECT_EQ(predictor.calls, t + 1);
      EXPECT_EQ(predictor.last_n, k * 5);  // every track of every row in one call
      for (int i = 0; i < k; ++i) {
        const float* s = &states[i * sd];
        if (!pag_kf) {
          for (int f = 0; f < d; ++f) ASSERT_EQ(s[f], obs[i * d + f]);  // raw observation fields
        }
        for (int slot = 0; slot < 5; ++slot) {
          // With pag_kf the state's slot shows the filter's estimate, and the
          // fused future (confidence 1) is exactly the prediction: estimate +
          // (3, -2) m. Without it the slot shows the report, so only the
          // confidence and the offset from the filter hold.
          EXPECT_EQ(s[d + 10 + slot], 1.0f);
          if (pag_kf) {
            EXPECT_NEAR(s[d + 2 * slot] - s[env::kObsDynamic + 2 * slot], 3.0 / arena, 1e-5);
            EXPECT_NEAR(s[d + 2 * slot + 1] - s[env::kObsDynamic + 2 * slot + 1], -2.0 / arena, 1e-5);
          }
        }
      }
    }
  }
}

// The pipeline's contract on its caller: a copy's first row starts an
// episode, and a copy appears at most once per call.
TEST(PerceptionPipelineDeathTest, AFirstRowWithoutStartOrARepeatedCopyIsACheckFailure) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  const config::Config c = S3d5Config({"perception.pag_kf=true"});
  env::UavEnv env(c.env());
  const int d = env::ObservationDim(c.env());
  std::vector<float> obs(2 * d), states(2 * (d + 15));
  env.Reset(1, obs.data());
  std::copy_n(obs.begin(), d, obs.begin() + d);
  const env::SensorFrame* frames[2] = {&env.sensor(), &env.sensor()};
  const int copy = 0;
  const uint8_t no = 0;
  EXPECT_DEATH(PerceptionPipeline(c).Process({1, &copy, obs.data(), frames, &no}, states.data()),
               "must start an episode");
  const int twice[2] = {1, 1};
  const uint8_t starts[2] = {1, 1};
  EXPECT_DEATH(PerceptionPipeline(c).Process({2, twice, obs.data(), frames, starts}, states.data()), "twice");
}

}  // namespace
}  // namespace dtd3::perception
