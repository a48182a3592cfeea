// Stand-alone runner of the replay core micro benchmark (replay_bench.h);
// `dtd3 bench` may call RunReplayBench too.
#include <iostream>

#include "replay_server/replay_bench.h"

int main() {
  dtd3::replay::RunReplayBench(std::cout);
  return 0;
}
