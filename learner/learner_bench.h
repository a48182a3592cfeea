// Learner micro-benchmarks: TD3 update rate and PolicyNetwork forward rate,
// on random data with the default AgentConfig (256-256 MLPs, act_dim 2).
// (including the input normalisation the defaults switch on). Compare with
// a PyTorch eager implementation of the same update run on the same machine
// with the same batch size, state size and thread count.
#ifndef DTD3_LEARNER_LEARNER_BENCH_H_
#define DTD3_LEARNER_LEARNER_BENCH_H_

#include <ostream>

namespace dtd3::learner {

// Calls nn::SetTorchThreads(threads), then prints one JSON line per metric:
//   {"bench":"learner","metric":"td3_updates_per_s","value":...,"unit":"updates/s",
//    "batch":64,"obs":44,"threads":1}
//   {"bench":"learner","metric":"policy_forwards_per_s",...,"batch":16,...}  (and batch 64)
// Takes a few seconds. Throws std::invalid_argument for non-positive arguments.
void RunLearnerBench(std::ostream& out, int obs_dim, int batch, int threads);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_LEARNER_BENCH_H_
