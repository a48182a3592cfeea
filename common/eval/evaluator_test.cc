#include "common/eval/evaluator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/config/config.h"
#include "common/env/uav_env.h"
#include "common/perception/perception_pipeline.h"
#include "common/perception/pipeline_policy.h"
#include "common/policy/state_dim.h"

namespace dtd3::eval {
namespace {

env::EpisodeMetrics Episode(env::Outcome outcome, double flight, double traj, double energy, double cost) {
  env::EpisodeMetrics m;
  m.outcome = outcome;
  m.flight_time_s = flight;
  m.trajectory_m = traj;
  m.energy = energy;
  m.episode_cost = cost;
  return m;
}

TEST(AggregateTest, RatesOverAllEfficiencyOverSuccesses) {
  const std::vector<env::EpisodeMetrics> eps = {
      Episode(env::Outcome::kGoal, 10, 20, 1, 0), Episode(env::Outcome::kGoal, 30, 40, 3, 2),
      Episode(env::Outcome::kCollision, 99, 99, 99, 5), Episode(env::Outcome::kTimeout, 250, 10, 50, 1)};
  const report::EvalReport r = Aggregate(eps);
  EXPECT_EQ(r.episodes(), 4);
  EXPECT_DOUBLE_EQ(r.success_rate(), 0.5);
  EXPECT_DOUBLE_EQ(r.collision_rate(), 0.25);
  EXPECT_DOUBLE_EQ(r.timeout_rate(), 0.25);
  EXPECT_DOUBLE_EQ(r.out_of_bounds_rate(), 0.0);
  EXPECT_DOUBLE_EQ(r.flight_time_s(), 20.0);
  EXPECT_DOUBLE_EQ(r.trajectory_m(), 30.0);
  EXPECT_DOUBLE_EQ(r.energy(), 2.0);
  EXPECT_DOUBLE_EQ(r.mean_cost(), 2.0);
}

TEST(AggregateTest, NoSuccessGivesZeroEfficiency) {
  const report::EvalReport r = Aggregate({Episode(env::Outcome::kCollision, 5, 5, 5, 1)});
  EXPECT_DOUBLE_EQ(r.success_rate(), 0.0);
  EXPECT_DOUBLE_EQ(r.flight_time_s(), 0.0);
}

// The mean gap is over the episodes that had an obstacle or threat to
// measure one to; with none it is unset and the JSON report says null
// (a 0 would read as a collision, "Infinity" is not a JSON number).
TEST(AggregateTest, TheMeanMinGapSkipsEpisodesWithoutAnyObstacleAndIsNullWithNone) {
  env::EpisodeMetrics near = Episode(env::Outcome::kGoal, 10, 20, 1, 0);
  near.min_gap_m = 1.5;
  env::EpisodeMetrics empty = Episode(env::Outcome::kGoal, 10, 20, 1, 0);
  empty.min_gap_m = std::numeric_limits<double>::infinity();
  const report::EvalReport some = Aggregate({near, empty});
  ASSERT_TRUE(some.has_mean_min_gap_m());
  EXPECT_DOUBLE_EQ(some.mean_min_gap_m(), 1.5);
  EXPECT_NE(ReportToJson(some).find("\"mean_min_gap_m\": 1.5"), std::string::npos) << ReportToJson(some);

  const report::EvalReport none = Aggregate({empty, empty});
  EXPECT_FALSE(none.has_mean_min_gap_m());
  const std::string json = ReportToJson(none);
  EXPECT_NE(json.find("\"mean_min_gap_m\": null"), std::string::npos) << json;
  EXPECT_EQ(json.find("Infinity"), std::string::npos) << json;
}

TEST(EpisodesToCsvTest, OneRowPerEpisodeInOrderWithItsOutcomeAndCost) {
  env::EpisodeMetrics a = Episode(env::Outcome::kGoal, 10.5, 20, 1, 0);
  a.steps = 105;
  a.min_gap_m = 1.25;
  a.episode_return = 200.5;
  env::EpisodeMetrics b = Episode(env::Outcome::kCollision, 4, 9, 1, 7);
  b.steps = 40;
  b.min_gap_m = -0.1;
  const std::string csv = EpisodesToCsv({a, b});
  EXPECT_EQ(csv, std::string("episode,outcome,steps,cost,min_gap_m,return,flight_time_s\n") + "0," +
                     env::OutcomeName(env::Outcome::kGoal) + ",105,0,1.250,200.500,10.50\n" + "1," +
                     env::OutcomeName(env::Outcome::kCollision) + ",40,7,-0.100,0.000,4.00\n");
}

// A policy of its own, so the evaluator's tests need no planner (the
// planners' tests use the evaluator): the same action for every copy, full
// speed ahead with a slight left turn, so episodes end in varied ways.
class ConstantPolicy : public policy::BatchPolicy {
 public:
  explicit ConstantPolicy(int obs_dim) : obs_dim_(obs_dim) {}
  std::string name() const override { return "constant"; }
  int obs_dim() const override { return obs_dim_; }
  int act_dim() const override { return 2; }
  void Act(const float*, int n, float* actions) override {
    for (int i = 0; i < n; ++i) {
      actions[2 * i] = 1.0f;
      actions[2 * i + 1] = 0.1f;
    }
  }

 private:
  int obs_dim_;
};

TEST(EvaluatorTest, ResultDoesNotDependOnTheNumberOfCopies) {
  const config::Config c = config::LoadConfig("", {"env.dynamic_obstacles=3"});
  ConstantPolicy constant(env::ObservationDim(c.env()));
  EvalOptions one;
  one.episodes = 12;
  one.num_envs = 1;
  EvalOptions many = one;
  many.num_envs = 5;
  const EvalResult a = Evaluate(c.env(), &constant, one);
  const EvalResult b = Evaluate(c.env(), &constant, many);
  for (int e = 0; e < one.episodes; ++e) {
    EXPECT_EQ(a.episodes[e].steps, b.episodes[e].steps) << e;
    EXPECT_EQ(a.episodes[e].outcome, b.episodes[e].outcome) << e;
    EXPECT_DOUBLE_EQ(a.episodes[e].trajectory_m, b.episodes[e].trajectory_m) << e;
  }
}

TEST(EvaluatorTest, TracesFollowTheEpisode) {
  const config::Config c = config::LoadConfig("", {"env.dynamic_obstacles=2"});
  ConstantPolicy constant(env::ObservationDim(c.env()));
  EvalOptions options;
  options.episodes = 3;
  options.trace_episodes = 2;
  const EvalResult r = Evaluate(c.env(), &constant, options);
  ASSERT_EQ(r.traces.size(), 2u);
  for (const auto& t : r.traces) {
    EXPECT_EQ(static_cast<int>(t.uav.size()), t.metrics.steps + 1);
    ASSERT_EQ(t.threats.size(), 2u);
    EXPECT_EQ(t.threats[0].size(), t.uav.size());
    double length = 0;
    for (size_t i = 1; i < t.uav.size(); ++i) length += env::Norm(t.uav[i] - t.uav[i - 1]);
    EXPECT_NEAR(length, t.metrics.trajectory_m, 1e-6);
  }
}

// A stateless policy that records how the evaluator drives it.
class RecordingPolicy : public policy::BatchPolicy {
 public:
  explicit RecordingPolicy(int obs_dim) : obs_dim_(obs_dim) {}
  std::string name() const override { return "recording"; }
  int obs_dim() const override { return obs_dim_; }
  int act_dim() const override { return env::kActDim; }
  void Act(const float*, int n, float* actions) override {
    std::fill(actions, actions + n * env::kActDim, 0.5f);
    act_rows += n;
  }
  void ActCopies(const float* obs, const int* copies, int n, float* actions) override {
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(copies[i], 0);
      EXPECT_LT(copies[i], num_truth);
      // Each row is the observation of the copy it is labelled with.
      if (copies[i] >= 0 && copies[i] < num_truth) {
        EXPECT_FLOAT_EQ(obs[i * obs_dim_ + env::kObsGoalPos] * 100.0f, static_cast<float>(truth[copies[i]].goal().x));
      }
    }
    BatchPolicy::ActCopies(obs, copies, n, actions);
  }
  void BeginEpisode(int copy) override { ++episodes_begun, last_copy_begun = copy; }
  void AttachGroundTruth(const env::UavEnv* copies, int num_copies) override {
    truth = copies;
    num_truth = num_copies;
    ++attachments;
  }
  int64_t act_rows = 0;
  int episodes_begun = 0, last_copy_begun = -1, attachments = 0, num_truth = 0;
  const env::UavEnv* truth = nullptr;

 private:
  int obs_dim_;
};

TEST(EvaluatorTest, DrivesStatefulPoliciesPerCopy) {
  const config::Config c = config::LoadConfig("", {"env.dynamic_obstacles=2"});
  RecordingPolicy policy(env::ObservationDim(c.env()));
  EvalOptions options;
  options.episodes = 7;
  options.num_envs = 3;
  const EvalResult r = Evaluate(c.env(), &policy, options);
  EXPECT_EQ(policy.episodes_begun, 7);
  EXPECT_EQ(policy.attachments, 2);  // attached, then detached
  EXPECT_EQ(policy.truth, nullptr);
  EXPECT_EQ(policy.num_truth, 0);
  int64_t steps = 0;
  for (const auto& m : r.episodes) steps += m.steps;
  EXPECT_EQ(policy.act_rows, steps);
  EXPECT_EQ(r.decisions, steps);
  EXPECT_GT(r.decision_ms, 0.0);
}

// Wraps a pipeline and checks what the evaluator feeds it through a
// PipelinePolicy: a copy's first row after each reset is an episode start,
// later rows are not, and each row's observation comes from its frame.
class CheckingPipeline : public perception::ObservationPipeline {
 public:
  CheckingPipeline(std::unique_ptr<perception::ObservationPipeline> inner, double arena_m)
      : inner_(std::move(inner)), arena_m_(arena_m) {}
  int obs_dim() const override { return inner_->obs_dim(); }
  int state_dim() const override { return inner_->state_dim(); }
  void Process(const perception::PipelineRows& rows, float* states) override {
    for (int j = 0; j < rows.n; ++j) {
      starts += rows.episode_start[j];
      EXPECT_NEAR(rows.obs[j * obs_dim() + env::kObsUavPos] * arena_m_, rows.frames[j]->uav_pos.x, 1e-3);
    }
    ++calls;
    inner_->Process(rows, states);
  }
  int starts = 0, calls = 0;

 private:
  std::unique_ptr<perception::ObservationPipeline> inner_;
  double arena_m_;
};

// Steers at the goal from the state's goal direction; records the state rows.
class StateRecordingPolicy : public policy::BatchPolicy {
 public:
  explicit StateRecordingPolicy(int dim) : dim_(dim) {}
  std::string name() const override { return "inner"; }
  int obs_dim() const override { return dim_; }
  int act_dim() const override { return env::kActDim; }
  void Act(const float* states, int n, float* actions) override {
    for (int i = 0; i < n; ++i) {
      rows.emplace_back(states + i * dim_, states + (i + 1) * dim_);
      actions[2 * i] = 0.5f;
      actions[2 * i + 1] = 0.0f;
    }
  }
  std::vector<std::vector<float>> rows;

 private:
  int dim_;
};

// A policy trained with the perception front end is evaluated on the
// pipeline's states: one pipeline call per tick, the episode starts passed
// on, and the states carry the filtered fields and the future block.
TEST(EvaluatorTest, FeedsAPipelinePolicyTheSensorFramesAndEpisodeStarts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  const config::Config c =
      config::LoadConfig("", {"env.dynamic_obstacles=2", "env.max_steps=30", "perception.pag_kf=true"});
  const int d = env::ObservationDim(c.env()), sd = policy::PolicyStateDim(c);
  ASSERT_EQ(sd, d + policy::kFusedExtraDim);
  StateRecordingPolicy inner(sd);
  auto checking = std::make_unique<CheckingPipeline>(perception::MakeObservationPipeline(c), c.env().arena_size_m());
  CheckingPipeline* pipeline = checking.get();
  perception::PipelinePolicy policy(std::move(checking), &inner);
  EXPECT_EQ(policy.obs_dim(), d);
  EvalOptions options;
  options.episodes = 5;
  options.num_envs = 2;
  const EvalResult r = Evaluate(c.env(), &policy, options);
  EXPECT_EQ(pipeline->starts, 5);
  int64_t steps = 0;
  for (const auto& m : r.episodes) steps += m.steps;
  EXPECT_EQ(static_cast<int64_t>(inner.rows.size()), steps);
  EXPECT_LT(pipeline->calls, static_cast<int>(inner.rows.size()));  // batched: one call per tick, not per row
  int with_future = 0;
  for (const auto& row : inner.rows) {
    ASSERT_EQ(static_cast<int>(row.size()), sd);
    with_future += row[d + 10] > 0.0f && row[d + 11] > 0.0f && row[d + 12] == 0.0f;  // 2 threats, 3 empty slots
  }
  EXPECT_EQ(with_future, static_cast<int>(inner.rows.size()));
  // A mismatched inner policy is refused.
  StateRecordingPolicy wrong(d);
  EXPECT_DEATH(perception::PipelinePolicy(perception::MakeObservationPipeline(c), &wrong), "check failed");
}

// Traced episodes of a perception policy carry what its front end believed
// at every decision (one entry per step, every threat), close to the truth;
// a policy without a front end leaves them empty.
TEST(EvaluatorTest, TracesOfAPerceptionPolicyCarryItsTrackEstimates) {
  const config::Config c = config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto",
                                              {"perception.pag_kf=true"});
  StateRecordingPolicy inner(policy::PolicyStateDim(c));
  perception::PipelinePolicy policy(perception::MakeObservationPipeline(c, 2), &inner);
  EvalOptions options;
  options.episodes = 3;
  options.num_envs = 2;
  options.trace_episodes = 2;
  const EvalResult r = Evaluate(c.env(), &policy, options);
  ASSERT_EQ(r.traces.size(), 2u);
  double squared = 0;
  int points = 0, predictions = 0;
  for (const auto& t : r.traces) {
    ASSERT_EQ(t.estimates.size() + 1, t.uav.size());  // a decision at every position but the last
    for (size_t step = 0; step < t.estimates.size(); ++step) {
      ASSERT_EQ(t.estimates[step].size(), t.threats.size());
      for (const env::TrackEstimate& e : t.estimates[step]) {
        ASSERT_GE(e.track_id, 0);
        ASSERT_LT(e.track_id, static_cast<int>(t.threats.size()));
        const env::Vec2 err = e.estimate - t.threats[e.track_id][step];
        squared += err.x * err.x + err.y * err.y;
        ++points;
        predictions += e.has_prediction && e.confidence > 0.0 && e.confidence <= 1.0;
      }
    }
  }
  ASSERT_GT(points, 100);
  EXPECT_EQ(predictions, points);
  // The filter's RMSE on s3d5 tracks is ~1.3 m (raw reports ~2.4 m); a
  // trace off by a step or built from another copy would be far worse.
  EXPECT_LT(std::sqrt(squared / points), 2.0);

  ConstantPolicy constant(env::ObservationDim(c.env()));
  const EvalResult plain = Evaluate(c.env(), &constant, options);
  ASSERT_EQ(plain.traces.size(), 2u);
  EXPECT_TRUE(plain.traces[0].estimates.empty());
}

}  // namespace
}  // namespace dtd3::eval
