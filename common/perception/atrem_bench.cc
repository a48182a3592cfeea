// atrem_bench: time of one AtremPredictor::Forward over N track histories at
// the default sizes, on one thread, as JSON lines (one per N). Untrained
// weights (the cost does not depend on them); inputs are fixed pseudo-random
// rows. A stop-gap until `dtd3 bench perception` exists.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/nn/policy.h"
#include "common/perception/atrem.h"

int main() {
  using dtd3::perception::AtremPredictor;
  using dtd3::perception::AtremShape;
  dtd3::nn::SetTorchThreads(1);
  const AtremShape shape = AtremShape::Default();
  AtremPredictor predictor(shape, 1);
  for (const int n : {5, 16 * 5, 64 * 5}) {
    std::vector<float> x(static_cast<size_t>(n) * shape.input_floats());
    for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(std::sin(0.37 * static_cast<double>(i)));
    std::vector<float> d(2 * n), s(n), c(n);
    for (int w = 0; w < 20; ++w) predictor.Forward(x.data(), n, {d.data(), s.data(), c.data()});
    std::vector<double> us;
    for (int r = 0; r < 200; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      predictor.Forward(x.data(), n, {d.data(), s.data(), c.data()});
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(us.begin(), us.end());
    std::printf("{\"bench\":\"atrem_forward\",\"tracks\":%d,\"median_us\":%.1f,\"p10_us\":%.1f,\"us_per_track\":%.2f}\n",
                n, us[us.size() / 2], us[us.size() / 10], us[us.size() / 2] / n);
  }
  return 0;
}
