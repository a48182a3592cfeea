// The teacher's action on its way from an actor to the learner: the rollout
// worker writes it into the transition's teacher block
// (dds::TransitionLayout::expert_dim), the replay table stores and samples
// the action row whole, and the learner's SplitTeacherBlock hands the agent
// the executed actions and the teacher's (NaN where no teacher labelled).
#include "learner/teacher_block.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "actor/rollout_worker.h"
#include "common/dds/layout.h"
#include "common/perception/perception_pipeline.h"
#include "replay_server/replay_config.h"
#include "replay_server/table.h"

namespace dtd3 {
namespace {

// Acts (1, 0) on every copy: the executed action.
class StraightOn : public policy::BatchPolicy {
 public:
  std::string name() const override { return "straight"; }
  int obs_dim() const override { return env::kObsDim; }
  int act_dim() const override { return env::kActDim; }
  void Act(const float*, int n, float* actions) override {
    for (int i = 0; i < n; ++i) actions[2 * i] = 1.0f, actions[2 * i + 1] = 0.0f;
  }
};

// The teacher's action is a function of the observation it was shown:
// (x, y) / arena of the UAV, so a sampled record can be checked against
// its own state. Records what it was told was executed.
class PositionTeacher : public policy::BatchPolicy {
 public:
  std::string name() const override { return "position-teacher"; }
  int obs_dim() const override { return env::kObsDim; }
  int act_dim() const override { return env::kActDim; }
  void Act(const float* obs, int n, float* actions) override {
    last_n = n;
    for (int i = 0; i < n; ++i) {
      actions[2 * i] = obs[i * env::kObsDim + env::kObsUavPos];
      actions[2 * i + 1] = obs[i * env::kObsDim + env::kObsUavPos + 1];
    }
  }
  void ObserveExecutedActions(const float* actions, int n) override {
    executed.assign(actions, actions + 2 * n);
  }
  int last_n = 0;
  std::vector<float> executed;
};

config::EnvConfig PaperEnv() {
  config::EnvConfig env;
  env.set_observation(config::EnvConfig::PAPER);  // rows of kObsDim, state = observation
  env.set_max_steps(6);
  return env;
}

config::ActorConfig TeacherActor(double fraction) {
  config::ActorConfig a;
  a.set_num_envs(4);
  a.set_warmup_steps(0);
  a.set_exploration_noise(0.0);
  a.set_batch_transitions(64);
  a.set_teacher_fraction(fraction);
  return a;
}

TEST(TeacherBlockTest, TheTeachersActionArrivesIntactAtTheLearnerAndOnlyForLabelledCopies) {
  StraightOn policy;
  PositionTeacher teacher;
  perception::IdentityPipeline pipeline;
  actor::RolloutWorker worker(PaperEnv(), TeacherActor(0.5), &policy, &pipeline, 1, 0.99, nullptr, &teacher);
  const dds::TransitionLayout layout = worker.layout();
  ASSERT_EQ(layout.expert_dim, env::kActDim + 1);
  EXPECT_NE(layout.Hash(), (dds::TransitionLayout{layout.obs_dim, layout.act_dim, 1, 0.99}.Hash()));
  for (int t = 0; t < 10; ++t) worker.Tick();
  EXPECT_EQ(teacher.last_n, 2);  // round(0.5 * 4) copies labelled
  EXPECT_EQ(teacher.executed, (std::vector<float>{1, 0, 1, 0}));

  std::vector<float> data;
  std::vector<uint8_t> flags;
  const int n = worker.TakeBatch(64, &data, &flags);
  ASSERT_EQ(n, 40);
  ASSERT_EQ(data.size(), static_cast<size_t>(n) * layout.floats_per_item());

  // Into a replay table, whose rows are the action row whole, and out again.
  const replay::TransitionShape shape{layout.obs_dim, layout.action_width()};
  config::ReplayConfig rc;
  rc.set_sampler(config::ReplayConfig::UNIFORM);
  rc.set_capacity(n);
  rc.set_min_size_to_sample(1);
  rc.set_samples_per_insert(0.0);
  replay::Table table(replay::TablePartsFrom(rc), shape);
  std::vector<int32_t> ids(n, 0);
  std::vector<int64_t> versions(n);
  for (int i = 0; i < n; ++i) versions[i] = i;
  replay::TransitionSpan in;
  in.size = n;
  in.shape = shape;
  in.obs = data.data() + layout.obs(n);
  in.action = data.data() + layout.action(n);
  in.reward = data.data() + layout.reward(n);
  in.cost = data.data() + layout.cost(n);
  in.next_obs = data.data() + layout.next_obs(n);
  in.terminated = flags.data() + layout.terminated(n);
  in.truncated = flags.data() + layout.truncated(n);
  in.actor_id = ids.data();
  in.policy_version = versions.data();
  std::vector<replay::Key> keys(n);
  ASSERT_TRUE(table.InsertBatch(in, nullptr, std::chrono::milliseconds(100), keys.data()).ok());
  const int b = 200;
  replay::SampleBuffers out(b, shape);
  ASSERT_TRUE(table.SampleBatch(b, std::chrono::milliseconds(100), out.Output()).ok());

  std::vector<float> actions, expert;
  learner::SplitTeacherBlock(layout, out.transitions.action.data(), b, &actions, &expert);
  int labelled = 0;
  for (int i = 0; i < b; ++i) {
    const float* s = out.transitions.obs.data() + static_cast<size_t>(i) * layout.obs_dim;
    EXPECT_EQ(actions[2 * i], 1.0f);
    EXPECT_EQ(actions[2 * i + 1], 0.0f);
    if (std::isnan(expert[2 * i])) {
      EXPECT_TRUE(std::isnan(expert[2 * i + 1])) << i;
      continue;
    }
    ++labelled;
    EXPECT_EQ(expert[2 * i], s[env::kObsUavPos]) << i;
    EXPECT_EQ(expert[2 * i + 1], s[env::kObsUavPos + 1]) << i;
  }
  // Half the copies are labelled: about half of 200 draws (binomial, sd 7).
  EXPECT_GT(labelled, 60);
  EXPECT_LT(labelled, 140);
}

TEST(TeacherBlockTest, WithoutATeacherTheLayoutIsTheOneOfEveryEarlierBuild) {
  StraightOn policy;
  perception::IdentityPipeline pipeline;
  actor::RolloutWorker worker(PaperEnv(), TeacherActor(0.0), &policy, &pipeline, 1, 0.99);
  const dds::TransitionLayout l = worker.layout();
  EXPECT_EQ(l.expert_dim, 0);
  EXPECT_EQ(l.floats_per_item(), 2 * l.obs_dim + l.act_dim + 2);
  EXPECT_EQ(l.Hash(), (dds::TransitionLayout{l.obs_dim, l.act_dim, 1, 0.99}.Hash()));
  // A fraction with no teacher labels nothing, and says so in its layout.
  actor::RolloutWorker unlabelled(PaperEnv(), TeacherActor(0.25), &policy, &pipeline, 1, 0.99);
  EXPECT_EQ(unlabelled.layout().expert_dim, 0);
  // With a teacher and fraction 0 there is no block either.
  PositionTeacher teacher;
  actor::RolloutWorker off(PaperEnv(), TeacherActor(0.0), &policy, &pipeline, 1, 0.99, nullptr, &teacher);
  EXPECT_EQ(off.layout().expert_dim, 0);
  for (int t = 0; t < 3; ++t) off.Tick();
  EXPECT_EQ(teacher.last_n, 0);  // never asked
}

}  // namespace
}  // namespace dtd3
