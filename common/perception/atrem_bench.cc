// atrem_bench: time of one AtremPredictor::Forward (the torch-free
// AtremInference path) over N track histories at the default sizes, on one
// thread, as JSON lines (one per N), with its FLOP rate
// (AtremInference::FlopsPerTrack) and, for comparison, the LibTorch forward
// of the same network (TorchForward). Untrained weights (the cost does not
// depend on them); inputs are fixed pseudo-random rows. The per-env-step
// figures with the whole actor tick are `dtd3 bench perception`'s.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/nn/policy.h"
#include "common/perception/atrem.h"
#include "common/perception/atrem_inference.h"

namespace {

using dtd3::perception::AtremOutputs;
using dtd3::perception::AtremPredictor;

// Median and 10th percentile of `reps` calls, microseconds.
template <typename Call>
std::pair<double, double> Time(int reps, Call call) {
  for (int w = 0; w < std::max(3, reps / 10); ++w) call();
  std::vector<double> us;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    call();
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[us.size() / 10]};
}

}  // namespace

int main() {
  using dtd3::perception::AtremShape;
  dtd3::nn::SetTorchThreads(1);
  const AtremShape shape = AtremShape::Default();
  const double flops = dtd3::perception::AtremInference::FlopsPerTrack(shape);
  AtremPredictor predictor(shape, 1);
  for (const int n : {5, 16 * 5, 64 * 5}) {
    std::vector<float> x(static_cast<size_t>(n) * shape.input_floats());
    for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(std::sin(0.37 * static_cast<double>(i)));
    std::vector<float> d(2 * n), s(n), c(n);
    const AtremOutputs out{d.data(), s.data(), c.data()};
    const auto fast = Time(200, [&] { predictor.Forward(x.data(), n, out); });
    const auto torch = Time(n > 100 ? 20 : 50, [&] { predictor.TorchForward(x.data(), n, out); });
    std::printf(
        "{\"bench\":\"atrem_forward\",\"tracks\":%d,\"median_us\":%.1f,\"p10_us\":%.1f,\"us_per_track\":%.2f,"
        "\"gflops\":%.1f,\"torch_median_us\":%.1f,\"torch_us_per_track\":%.2f,\"speedup\":%.1f}\n",
        n, fast.first, fast.second, fast.first / n, flops * n / fast.first / 1e3, torch.first, torch.first / n,
        torch.first / fast.first);
  }
  return 0;
}
