// Agent: the interface every off-policy learner agent implements (TD3 and
// I-TD3 today; DDPG, SAC, TD3-EE and Dynamic-TD3 plug in through MakeAgent, learner/agent_factory.h).
//
// Data path: replay server -> Batch (plain float arrays, no copy) ->
// Agent::Update -> UpdateStats (losses, per-item |TD error| for priority
// updates, named metrics for the status line) ; Agent::ActorParameters ->
// weight broadcast -> actors' nn::PolicyNetwork::LoadFlatParameters ;
// actors' finished episodes -> learner service -> Agent::OnEpisode (what a
// constrained agent's Lagrange multiplier learns from).
//
// Torch-free on purpose: this header is included by the learner service and
// the CLI; LibTorch lives in the agents' .cc files.
// What each agent computes: docs/AGENTS.md.
//
// Threading: an Agent is not thread-safe. One thread (the learner loop)
// calls Update, ActorParameters, Save and Load; callers that share it
// synchronise externally.
#ifndef DTD3_LEARNER_AGENT_H_
#define DTD3_LEARNER_AGENT_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/util/status.h"

namespace dtd3::config {
class AgentConfig;
}  // namespace dtd3::config

namespace dtd3::learner {

// A read-only view over one sampled minibatch. All arrays are contiguous,
// row-major and owned by the caller; they must stay valid (and unchanged)
// for the duration of Update. Agents read them in place without copying.
struct Batch {
  int size = 0;                     // B
  int obs_dim = 0;                  // must equal the agent's
  int act_dim = 0;                  // must equal the agent's
  const float* obs = nullptr;       // [B * obs_dim]
  const float* act = nullptr;       // [B * act_dim], in [-1, 1]
  const float* reward = nullptr;    // [B]
  const float* cost = nullptr;      // [B]; ignored by agents without a cost critic (may be null)
  const float* next_obs = nullptr;  // [B * obs_dim]
  // [B], 1 if the episode terminated at this step (no bootstrapping), else 0.
  // A truncated (time-limit) step is 0: its value is still bootstrapped.
  const float* terminated = nullptr;
  // [B] importance-sampling weights of prioritized replay, scaling each
  // item's critic loss; null means all ones (uniform replay).
  const float* is_weights = nullptr;
  // [B * act_dim] the teacher's action for each item (actor.teacher_fraction),
  // a row of NaN where no teacher labelled it; null: no item is labelled.
  // Read only by the TD3 family's teacher term (agent.teacher_bc_weight).
  const float* expert_act = nullptr;
};

// One finished episode as an actor measured it (raw, unscaled units).
struct EpisodeReport {
  double cost = 0;       // undiscounted sum of the CMDP cost
  double ret = 0;        // undiscounted sum of the reward
  bool success = false;  // reached the goal
  int64_t length = 0;    // steps
};

// One named number an agent reports with an update (lambda, a second
// critic's loss, a temperature): the learner service forwards every one to
// its status line, status message and metrics.jsonl without knowing the
// names. `name` must point to storage that outlives the stats (a string
// literal) and be a JSON-safe identifier ([a-z0-9_]).
struct Metric {
  const char* name = nullptr;
  double value = 0;
};

// A fixed-capacity list of metrics: no heap allocation per update.
class MetricList {
 public:
  static constexpr int kCapacity = 16;
  // DTD3_CHECKs that it is not full (an agent reporting more than
  // kCapacity metrics is a programming error caught by its first test).
  void Add(const char* name, double value);
  int size() const { return size_; }
  const Metric* begin() const { return items_.data(); }
  const Metric* end() const { return items_.data() + size_; }
  // The value of `name`, or nullptr when absent. O(size).
  const double* Find(const char* name) const;

 private:
  std::array<Metric, kCapacity> items_{};
  int size_ = 0;
};

struct UpdateStats {
  // Critic loss: sum over critics of mean_i(w_i * (Q(s_i, a_i) - y_i)^2).
  float critic_loss = 0.0f;
  // True if this update also stepped the actor (and the targets).
  bool actor_updated = false;
  // -mean_i Q1(s_i, pi(s_i)); 0 when !actor_updated.
  float actor_loss = 0.0f;
  // mean_i Q1(s_i, a_i) before the update.
  float mean_q = 0.0f;
  // [B] per-item |TD error| before the update, for priority updates. For
  // twin critics it is the mean of |y - Q1| and |y - Q2| (so neither critic's
  // error is ignored); for a single critic it is |y - Q|.
  std::vector<float> td_errors;
  // Agent-specific numbers beyond the four above (empty for TD3).
  MetricList metrics;
};

class Agent {
 public:
  virtual ~Agent() = default;

  // One gradient step on `batch`. A batch whose dimensions do not match
  // the agent or a null required array is a DTD3_CHECK (the learner builds
  // batches of the agent's dimensions, learner/batch_view.h).
  // The batch's rewards are raw: the agent applies agent.reward_scale
  // itself (costs are never scaled).
  virtual UpdateStats Update(const Batch& batch) = 0;

  // A finished episode an actor reported, in arrival order. Agents that do
  // not learn from episodes ignore it. Part of the agent's state for Save/
  // Load where it matters (a constrained agent's multiplier). A negative or
  // non-finite cost is a DTD3_CHECK (the wire check refuses such reports,
  // common/dds/wire_checks.h).
  virtual void OnEpisode(const EpisodeReport& episode) { (void)episode; }

  // Deterministic policy (no exploration noise) for evaluation:
  // obs [batch, obs_dim] -> actions [batch, act_dim] in [-1, 1].
  virtual void Act(const float* obs, int batch, float* actions) const = 0;

  // The current actor as the flat float32 vector nn::PolicyNetwork loads
  // (same order, same values, bit for bit). Resizes *out.
  virtual void ActorParameters(std::vector<float>* out) const = 0;
  // Equals nn::PolicyNetwork(obs_dim, act_dim, hidden, seed, head).LayoutHash()
  // for the agent's head (policy::PolicyHeadFor(config)).
  virtual uint64_t PolicyLayoutHash() const = 0;

  // Writes a complete checkpoint (networks, targets, optimizers, RNG state,
  // update count, config) to directory `dir`, atomically: it is built in
  // "<dir>.tmp" and renamed over `dir`, so `dir` is always either the old
  // or the new checkpoint. INTERNAL on an I/O failure (`dir` unchanged).
  [[nodiscard]] virtual util::Status Save(const std::string& dir) const = 0;
  // Restores a checkpoint written by Save of the same kind and dimensions,
  // so that the next Update equals the one the saved agent would have made.
  // NOT_FOUND without a checkpoint, FAILED_PRECONDITION for another agent's
  // (the message names the field and both values), DATA_LOSS for a corrupt
  // one; after a failure the agent may be part-loaded: do not train it.
  [[nodiscard]] virtual util::Status Load(const std::string& dir) = 0;

  // Number of Update calls so far (restored by Load).
  virtual int64_t updates() const = 0;
  virtual int obs_dim() const = 0;
  virtual int act_dim() const = 0;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_AGENT_H_
