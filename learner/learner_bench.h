// Measurement primitives of `dtd3 bench learner` (the command itself, the
// PyTorch reference runs and the ratios are app/bench/learner_bench.cc;
// the method is docs/BENCHMARKS.md). Torch-free header: LibTorch stays in
// learner_bench.cc.
//
// Every function here runs on the calling thread with whatever torch thread
// count the caller set (nn::SetTorchThreads); none is thread-safe.
#ifndef DTD3_LEARNER_LEARNER_BENCH_H_
#define DTD3_LEARNER_LEARNER_BENCH_H_

#include <optional>
#include <string>

namespace dtd3::config {
class AgentConfig;
}  // namespace dtd3::config

namespace dtd3::learner {

inline constexpr int kBenchActDim = 2;  // the UAV's action (common/env/types.h kActDim)

struct UpdateTiming {
  double updates_per_s = 0;
  double seconds = 0;  // wall time of the timed updates only
  // The same per CPU second of this process (CLOCK_PROCESS_CPUTIME_ID): on
  // a shared machine it leaves out the time the process waited for a core.
  double cpu_updates_per_s = 0;
  int updates = 0;
};

// Builds MakeAgent(config, obs_dim, kBenchActDim) and times Agent::Update
// on one fixed random batch of `batch` transitions (states N(0, 1), actions
// U(-1, 1), rewards N(0, 1), costs U(0, 1), terminated 0, and prioritized
// importance weights U(0.1, 1) when `is_weights`, and the first
// round(teacher_fraction * batch) items labelled with a teacher action
// U(-1, 1), the rest NaN rows, as the MPC teacher labels a launched run's
// transitions: actor.teacher_fraction): `warmup` untimed updates, then
// `updates` timed ones. MakeAgent's exceptions propagate unchanged
// (std::invalid_argument "... is not implemented yet ..." for a kind that
// has not landed). Throws std::invalid_argument for batch or updates < 1
// or warmup < 0.
UpdateTiming TimeAgentUpdates(const config::AgentConfig& config, int obs_dim, int batch, int warmup, int updates,
                              bool is_weights, double teacher_fraction = 0.0);

// Plain single-precision GEMM C[m x n] = A[m x k] B[k x n] through
// torch::mm_out (LibTorch's BLAS: OpenBLAS here), repeated for at least
// `seconds` after a short warm-up: 2 m k n / time in GFLOP/s, per wall
// second and per CPU second of this process.
struct Gflops {
  double wall = 0, cpu = 0;
};
Gflops SgemmGflops(int m, int k, int n, double seconds);

// nn::PolicyNetwork(obs_dim, kBenchActDim, hidden).Forward calls per second
// on a [batch, obs_dim] input, for at least `seconds`.
double PolicyForwardsPerSecond(int obs_dim, int hidden, int batch, double seconds);

// Floating-point operations of the matrix products of one Agent::Update,
// counted from the layer shapes (docs/BENCHMARKS.md has the rules): per
// Linear(in, out) over B rows, 2 B in out for the forward, as much again for
// the weight gradient and for the input gradient where autograd computes
// them. Averaged over policy_delay updates (the actor step runs on one in
// policy_delay). Bias adds, activations, losses and Adam are not counted
// (under 1 % at hidden 256).
struct FlopCount {
  double per_update = 0;
  // "implementation": follows the agent's code in learner/ as it is now;
  // "assumed": the textbook algorithm (DDPG, SAC), to be checked against
  // the agent once it lands.
  std::string basis;
};
// nullopt for a kind without a model (TD3_EE) and for agent.network
// SET_ENCODER (the model counts MLP layers only).
std::optional<FlopCount> UpdateFlops(const config::AgentConfig& config, int obs_dim, int act_dim, int batch);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_LEARNER_BENCH_H_
