// Multi-process DDS benchmarks of the distributed service, one JSON line per
// (case, metric) on `out`:
//   {"bench": "...", "metric": "...", "value": ..., "unit": "...", <case fields>}
//
//   RunTransportBench  synthetic actors -> a real `dtd3 replay` server:
//                      transitions/s stored with zero loss, and the raw
//                      Fast DDS rate of the same messages (no table), per
//                      transport (shm, udp) and actor count (1, 2, 4).
//   RunWeightsBench    learner-sized weights (kLatest, shm) to 1 and 4
//                      subscriber processes that apply them: latency p50/p99.
//   RunE2eBench        `dtd3 launch`-equivalent clusters with 1, 2, 4 actors:
//                      env steps/s, learner updates/s and busy fraction.
//   RunScaleBench      the same clusters with 1 ... 64 paced actors: stored
//                      vs offered transitions/s, replay CPU per 1,000,
//                      weights latency p50/p99, credits, resident memory.
//                      `seconds_per_case` is the measured window after the
//                      learner starts updating (15 is a good value).
//
// RunPerceptionBench (single process, no DDS; app/bench/perception_bench.cc)
// times the simulator, the perception pipeline, ATREM's forward (with its
// FLOP rate against a plain sgemm of the same run) and a whole actor tick,
// with and without ATREM, per env step for K = 1, 16, 64 copies on s3d5.
//
// Each case runs on its own DDS domain and namespace, with children that are
// fresh processes of this executable: a Run*Bench function started with the
// DTD3_BENCH_CHILD environment variable (app/bench/bench_util.h) runs a
// child role instead, so `<self> bench transport` and `<self> bench weights`
// must reach these functions with no other arguments. Logs and configs stay
// in /tmp/dtd3-bench-*. Returns 0, or 1 if a case failed (the failing line
// says why).
#ifndef DTD3_APP_BENCH_BENCHES_H_
#define DTD3_APP_BENCH_BENCHES_H_

#include <ostream>
#include <string>
#include <vector>

#include "idl/config.pb.h"

namespace dtd3::bench {

// Which cases `bench transport` runs. Every case of a (transport, actors)
// pair runs after that pair's raw case, whose rate is the ratio's reference.
struct TransportBenchOptions {
  double seconds_per_case = 2.0;
  std::vector<std::string> transports = {"shm", "udp"};
  std::vector<int> actors = {1, 2, 4};
  // raw, stored (a filling table), wrapped (a table that has wrapped: every
  // insert overwrites), mixed (stored while a client samples).
  std::vector<std::string> cases = {"raw", "stored", "wrapped", "mixed"};
  // mixed: the sampling client's pace in items/s (0 = as fast as its 4
  // requests in flight return).
  double sample_items_per_s = 0;
  // Instead: the stored case plain and in secure mode (base
  // transport.security_dir), 1 and 2 actors, and the ratio of the two.
  bool secure = false;
};

// Throws std::invalid_argument for an unknown transport or case, an actor
// count outside [1, 64] or a negative sample rate.
int RunTransportBench(const config::Config& base, std::ostream& out, const TransportBenchOptions& options);
int RunWeightsBench(const config::Config& base, std::ostream& out, double seconds_per_case);
int RunE2eBench(const config::Config& base, std::ostream& out, double seconds_per_case);

// `bench scale` (app/bench/e2e_bench.cc): clusters of `actors` paced actor
// processes each. Throws std::invalid_argument for a count outside
// [1, 256] or a pace <= 0.
struct ScaleBenchOptions {
  double seconds_per_case = 20.0;
  std::vector<int> actors = {1, 2, 4, 8, 16, 32, 64};
  double pace_env_steps_per_s = 100.0;
  std::string png;  // non-empty: the curve as a PNG there
};
int RunScaleBench(const config::Config& base, std::ostream& out, const ScaleBenchOptions& options);
int RunPerceptionBench(const config::Config& base, std::ostream& out, double seconds_per_case);

}  // namespace dtd3::bench

#endif  // DTD3_APP_BENCH_BENCHES_H_
