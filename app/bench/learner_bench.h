// `dtd3 bench learner`: agent update rates, the eager-PyTorch reference of
// the same TD3 update run by the same command, a plain sgemm of the hidden
// layer's shape, the paired ratios, and the actor-side policy forward rate.
// One process, no DDS. The method (pairing, FLOP counting) is
// docs/BENCHMARKS.md.
#ifndef DTD3_APP_BENCH_LEARNER_BENCH_H_
#define DTD3_APP_BENCH_LEARNER_BENCH_H_

#include <ostream>
#include <string>
#include <vector>

namespace dtd3::bench {

struct LearnerBenchOptions {
  // Agent kinds, lower case (td3, itd3, dynamic_td3, ddpg, sac, td3_ee).
  std::vector<std::string> kinds = {"td3", "dynamic_td3", "sac", "ddpg"};
  std::vector<int> obs = {29, 44};
  std::vector<int> batches = {64, 256};
  int threads = 1;
  int warmup = 50;        // untimed updates before each timed run (both sides)
  int updates = 500;      // timed updates per run (both sides)
  int repetitions = 3;    // paired repetitions per (obs, batch)
  bool is_weights = true; // prioritized importance weights in every batch
  // Items of every batch labelled by the teacher (the defaults' launched
  // runs: actor.teacher_fraction 1). Above 0 the update carries the
  // teacher term, which the PyTorch reference and the FLOP count do not:
  // neither is then reported.
  double teacher_fraction = 0.0;
  double seconds = 1.0;   // per sgemm and per policy-forward case
  std::string reference_script;  // the PyTorch reference; "" = DefaultReferenceScript()
  std::string python = "/usr/bin/python3";
};

// Where the reference script is looked for: next to this executable (the
// build tree: CMake copies learner/bench/td3_update_reference.py to
// build/app/), then <exe dir>/../share/dtd3/ (an installed tree). Returns
// the first that exists, else the first candidate.
std::string DefaultReferenceScript();

// Prints JSON lines (docs/BENCHMARKS.md lists them) on `out`. Returns 0, or
// 1 if an agent failed for another reason than not being implemented yet.
// Throws std::invalid_argument for options out of range.
int RunLearnerBench(const LearnerBenchOptions& options, std::ostream& out);

}  // namespace dtd3::bench

#endif  // DTD3_APP_BENCH_LEARNER_BENCH_H_
