// `dtd3 bench env`: raw simulator throughput on the s3d5 defaults (3 static,
// 5 dynamic obstacles, noise on) with uniform random actions, auto-resetting
// finished episodes. Prints one JSON line per case and observation layout:
//   {"bench": "env", "metric": "steps_per_s", "case": "single", "observation": "EGOCENTRIC", ...}
//   {"bench": "env", "metric": "steps_per_s", "case": "vec16", "observation": "EGOCENTRIC", ...}
// ("vec16" counts env steps, i.e. 16 x ticks), first on the default
// observation, then, as the reference in the same run, on the paper's 29
// values, and the ratio of the two per case
//   {"bench": "env", "metric": "ratio_to_paper_observation", "case": "single", "value": ...}
// Runs each case for about `seconds_per_case` of wall time on the calling
// thread.
#ifndef DTD3_COMMON_ENV_ENV_BENCH_H_
#define DTD3_COMMON_ENV_ENV_BENCH_H_

#include <ostream>

namespace dtd3::env {

void RunEnvBench(std::ostream& out, double seconds_per_case);

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_ENV_BENCH_H_
