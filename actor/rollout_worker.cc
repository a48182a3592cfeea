#include "actor/rollout_worker.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "common/util/check.h"

namespace dtd3::actor {
namespace {

uint64_t SplitMix(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double Uniform01(uint64_t* state) { return (SplitMix(state) >> 11) * 0x1.0p-53; }

}  // namespace

RolloutWorker::RolloutWorker(const config::EnvConfig& env, const config::ActorConfig& actor,
                             policy::BatchPolicy* policy, perception::ObservationPipeline* pipeline, int n_step,
                             double gamma, policy::BatchPolicy* warmup, policy::BatchPolicy* teacher)
    : actor_(actor),
      vec_(env, actor.num_envs(), actor.seed()),
      policy_(policy),
      pipeline_(pipeline),
      warmup_(warmup),
      teacher_(teacher),
      k_(actor.num_envs()),
      labelled_(static_cast<int>(std::lround(actor.teacher_fraction() * actor.num_envs()))),
      mixture_(actor, env::MixSeed(actor.seed(), 0x6d6978ull /* "mix" */)),
      policy_samples_(policy->samples_exploration()),
      rng_state_(env::MixSeed(actor.seed(), 0x5eedull)),
      n_step_(n_step),
      gamma_(gamma) {
  DTD3_CHECK(n_step >= 1) << "n_step (" + std::to_string(n_step) + ") must be >= 1";
  DTD3_CHECK(policy_->obs_dim() == pipeline_->state_dim() && policy_->act_dim() == env::kActDim)
      << "policy dimensions (" + std::to_string(policy_->obs_dim()) + ", " + std::to_string(policy_->act_dim()) +
             ") do not match the pipeline (" + std::to_string(pipeline_->state_dim()) + ", " +
             std::to_string(env::kActDim) + ")";
  DTD3_CHECK(pipeline_->obs_dim() == vec_.obs_dim()) << "pipeline obs_dim (" + std::to_string(pipeline_->obs_dim()) +
                                                            ") does not match the environment's observation (" +
                                                            std::to_string(vec_.obs_dim()) + ")";
  DTD3_CHECK(!(teacher_ != nullptr && (teacher_->obs_dim() != vec_.obs_dim() || teacher_->act_dim() != env::kActDim)))
      << "teacher " + teacher_->name() + " dimensions (" + std::to_string(teacher_->obs_dim()) + ", " +
             std::to_string(teacher_->act_dim()) + ") do not match the environment's (" +
             std::to_string(vec_.obs_dim()) + ", " + std::to_string(env::kActDim) + ")";
  layout_ = {pipeline_->state_dim(), env::kActDim, n_step_, gamma_};
  const bool labels = teacher_ != nullptr && actor.teacher_fraction() > 0;
  layout_.expert_dim = dds::ExpertDim(labels, env::kActDim);
  if (!labels) labelled_ = 0;
  teacher_actions_.resize(static_cast<size_t>(labelled_) * env::kActDim);
  const int sd = layout_.obs_dim;
  const int od = vec_.obs_dim();
  final_frames_.resize(k_);
  row_copies_.resize(k_);
  for (int i = 0; i < k_; ++i) row_copies_[i] = i;
  restart_copies_.resize(k_);
  restart_row_.resize(k_);
  row_frames_.resize(k_);
  restart_frames_.resize(k_);
  no_starts_.assign(k_, 0);
  all_starts_.assign(k_, 1);
  row_obs_.resize(k_ * od);
  restart_obs_.resize(k_ * od);
  restart_states_.resize(k_ * sd);
  obs_.resize(k_ * od);
  next_obs_.resize(k_ * od);
  final_obs_.resize(k_ * od);
  state_.resize(k_ * sd);
  next_state_.resize(k_ * sd);
  actions_.resize(k_ * env::kActDim);
  if (policy_samples_) normals_.resize(k_ * env::kActDim);
  results_.resize(k_);
  finished_.resize(k_);
  // Room for two outgoing batches plus one tick, so TakeRecords never has to
  // grow the buffer in steady state.
  records_.resize(static_cast<size_t>(2 * actor.batch_transitions() + k_ * n_step_) * record_stride());
  window_.resize(static_cast<size_t>(k_) * n_step_ * window_stride());
  head_.assign(k_, 0);
  count_.assign(k_, 0);
  if (!mixture_.empty()) {
    scenario_.resize(k_);
    next_scenario_.resize(k_);
    for (int i = 0; i < k_; ++i) {
      scenario_[i] = mixture_.Draw();
      const config::MixtureScenario& s = mixture_.scenario(scenario_[i]);
      vec_.set_obstacle_counts(i, s.static_obstacles(), s.dynamic_obstacles());
    }
  }
  vec_.Reset(obs_.data());
  for (int i = 0; i < static_cast<int>(next_scenario_.size()); ++i) DrawNextScenario(i);
  for (int i = 0; i < k_; ++i) {
    row_frames_[i] = &vec_.env(i).sensor();
    final_frames_[i] = vec_.env(i).sensor();  // sizes the vectors once
    if (warmup_ != nullptr) warmup_->BeginEpisode(i);
    if (i < labelled_) teacher_->BeginEpisode(i);
  }
  pipeline_->Process({k_, row_copies_.data(), obs_.data(), row_frames_.data(), all_starts_.data()}, state_.data());
}

double RolloutWorker::Gaussian() {
  // Box-Muller on the worker's own generator: reproducible everywhere.
  const double u1 = std::max(Uniform01(&rng_state_), 1e-300);
  const double u2 = Uniform01(&rng_state_);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void RolloutWorker::Tick() {
  const int sd = layout_.obs_dim;
  const bool warming_up = env_steps_ < actor_.warmup_steps();
  if (warming_up && warmup_ == nullptr) {
    for (float& a : actions_) a = static_cast<float>(2.0 * Uniform01(&rng_state_) - 1.0);
  } else {
    if (warming_up) {
      warmup_->Act(obs_.data(), k_, actions_.data());
    } else if (policy_samples_) {
      for (float& e : normals_) e = static_cast<float>(Gaussian());
      policy_->Sample(state_.data(), k_, normals_.data(), actions_.data());
    } else {
      policy_->Act(state_.data(), k_, actions_.data());
    }
    const double sigma = (!warming_up && policy_samples_) ? 0.0 : actor_.exploration_noise();
    if (sigma > 0) {
      for (float& a : actions_) a = static_cast<float>(std::clamp(a + sigma * Gaussian(), -1.0, 1.0));
    }
  }
  // The teacher's answer on the raw observation of the state each labelled
  // copy is in (copies 0..labelled_-1); never executed.
  if (labelled_ > 0) teacher_->Act(obs_.data(), labelled_, teacher_actions_.data());
  if (actor_.threat_curriculum_steps() > 0) {
    vec_.set_threat_presence(std::min(1.0, static_cast<double>(env_steps_) / actor_.threat_curriculum_steps()));
  }
  if (labelled_ > 0) teacher_->ObserveExecutedActions(actions_.data(), labelled_);
  vec_.Step(actions_.data(), next_obs_.data(), final_obs_.data(), results_.data(), finished_.data(),
            final_frames_.data());
  env_steps_ += k_;

  const int od = vec_.obs_dim();
  // s' of every copy: one pipeline call. For a finished episode it is built
  // from the final observation and frame, not the reset ones.
  int restarts = 0;
  std::memcpy(row_obs_.data(), next_obs_.data(), static_cast<size_t>(k_) * od * sizeof(float));
  for (int i = 0; i < k_; ++i) {
    const bool done = results_[i].terminated || results_[i].truncated;
    row_frames_[i] = done ? &final_frames_[i] : &vec_.env(i).sensor();
    if (!done) continue;
    std::memcpy(row_obs_.data() + i * od, final_obs_.data() + i * od, od * sizeof(float));
    restart_row_[i] = restarts;
    restart_copies_[restarts] = i;
    restart_frames_[restarts] = &vec_.env(i).sensor();
    std::memcpy(restart_obs_.data() + restarts * od, next_obs_.data() + i * od, od * sizeof(float));
    ++restarts;
  }
  pipeline_->Process({k_, row_copies_.data(), row_obs_.data(), row_frames_.data(), no_starts_.data()},
                     next_state_.data());
  // The first states of the new episodes: one more call, for those copies only.
  if (restarts > 0) {
    pipeline_->Process(
        {restarts, restart_copies_.data(), restart_obs_.data(), restart_frames_.data(), all_starts_.data()},
        restart_states_.data());
  }

  const int ad = env::kActDim;
  const int r_at = layout_.RowOffset(dds::Field::reward);  // reward, cost follow s, the action row
  const int c_at = layout_.RowOffset(dds::Field::cost);
  if (static_cast<size_t>(pending_ + k_ * n_step_) * record_stride() > records_.size()) {
    records_.resize(static_cast<size_t>(pending_ + k_ * n_step_) * record_stride());  // only if the service fell behind
  }
  for (int i = 0; i < k_; ++i) {
    const env::StepResult& r = results_[i];
    const bool done = r.terminated || r.truncated;
    float* slot = WindowSlot(i, (head_[i] + count_[i]) % n_step_);
    std::memcpy(slot, state_.data() + i * sd, sd * sizeof(float));
    std::memcpy(slot + sd, actions_.data() + i * ad, ad * sizeof(float));
    if (layout_.expert_dim > 0) {  // the teacher block: a_e and labelled, or zeros
      float* block = slot + sd + ad;
      const bool labelled = i < labelled_;
      for (int k = 0; k < ad; ++k) block[k] = labelled ? teacher_actions_[i * ad + k] : 0.0f;
      block[ad] = labelled ? 1.0f : 0.0f;
    }
    slot[r_at] = r.reward;
    slot[c_at] = r.cost;
    if (r.terminated && finished_[i].outcome == env::Outcome::kCollision) {
      slot[c_at] += static_cast<float>(collision_extra_cost_);
    }
    ++count_[i];
    const float* next = next_state_.data() + i * sd;
    if (done) {
      while (count_[i] > 0) EmitOldest(i, next, r.terminated, r.truncated);
      episodes_out_.push_back(finished_[i]);
      ++episodes_;
      if (!mixture_.empty()) {
        mixture_.Record(scenario_[i], finished_[i].outcome == env::Outcome::kGoal);
        scenario_[i] = next_scenario_[i];  // the episode VecEnv has just started
        DrawNextScenario(i);
      }
      std::memcpy(state_.data() + i * sd, restart_states_.data() + restart_row_[i] * sd, sd * sizeof(float));
      if (warmup_ != nullptr) warmup_->BeginEpisode(i);  // stateful planners restart their tracks
      if (i < labelled_) teacher_->BeginEpisode(i);
    } else {
      if (count_[i] == n_step_) EmitOldest(i, next, false, false);
      std::memcpy(state_.data() + i * sd, next, sd * sizeof(float));
    }
  }
  obs_.swap(next_obs_);
}

double RolloutWorker::CollisionCostToGo(int horizon, double gamma) {
  double sum = 0.0, discount = 1.0;
  for (int k = 1; k < horizon; ++k) {
    discount *= gamma;
    sum += discount;
  }
  return sum;
}

void RolloutWorker::DrawNextScenario(int i) {
  next_scenario_[i] = mixture_.Draw();
  const config::MixtureScenario& s = mixture_.scenario(next_scenario_[i]);
  vec_.set_obstacle_counts(i, s.static_obstacles(), s.dynamic_obstacles());
}

void RolloutWorker::EmitOldest(int i, const float* next_state, bool terminated, bool truncated) {
  const int sd = layout_.obs_dim;
  const int r_at = layout_.RowOffset(dds::Field::reward), c_at = layout_.RowOffset(dds::Field::cost);
  const float* first = WindowSlot(i, head_[i]);
  double reward = 0.0, cost = 0.0, discount = 1.0;
  for (int k = 0; k < count_[i]; ++k) {
    const float* entry = WindowSlot(i, (head_[i] + k) % n_step_);
    reward += discount * entry[r_at];
    cost += discount * entry[c_at];
    discount *= gamma_;
  }
  float* rec = records_.data() + static_cast<size_t>(pending_) * record_stride();
  std::memcpy(rec, first, r_at * sizeof(float));  // s a
  rec[r_at] = static_cast<float>(reward);
  rec[c_at] = static_cast<float>(cost);
  std::memcpy(rec + layout_.RowOffset(dds::Field::next_obs), next_state, sd * sizeof(float));
  rec[layout_.RowOffset(dds::Field::terminated)] = terminated ? 1.0f : 0.0f;
  rec[layout_.RowOffset(dds::Field::truncated)] = truncated ? 1.0f : 0.0f;
  ++pending_;
  head_[i] = (head_[i] + 1) % n_step_;
  --count_[i];
}

int RolloutWorker::TakeBatch(int max_count, std::vector<float>* data, std::vector<uint8_t>* flags) {
  const int n = std::min(max_count, pending_);
  const int stride = record_stride();
  data->resize(static_cast<size_t>(n) * layout_.floats_per_item());
  flags->resize(static_cast<size_t>(n) * dds::TransitionLayout::kFlagsPerItem);
  // Record row -> the field's block, field by field (transition_fields.h).
  for (int k = 0; k < dds::kNumTransitionFields; ++k) {
    const auto field = static_cast<dds::Field>(k);
    const int at = layout_.RowOffset(field), width = layout_.Width(field);
    const size_t block = layout_.Block(field, static_cast<size_t>(n));
    if (dds::kTransitionFields[k].flag) {
      uint8_t* f = flags->data() + block;
      for (int j = 0; j < n; ++j) f[j] = records_[static_cast<size_t>(j) * stride + at] != 0.0f;
    } else {
      float* d = data->data() + block;
      for (int j = 0; j < n; ++j) {
        std::memcpy(d + static_cast<size_t>(j) * width, records_.data() + static_cast<size_t>(j) * stride + at,
                    width * sizeof(float));
      }
    }
  }
  std::memmove(records_.data(), records_.data() + static_cast<size_t>(n) * stride,
               static_cast<size_t>(pending_ - n) * stride * sizeof(float));
  pending_ -= n;
  return n;
}

std::vector<env::EpisodeMetrics> RolloutWorker::TakeEpisodes() {
  std::vector<env::EpisodeMetrics> out;
  out.swap(episodes_out_);
  return out;
}

}  // namespace dtd3::actor
