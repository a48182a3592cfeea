#include "actor/scenario_sampler.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/util/check.h"

namespace dtd3::actor {

ScenarioSampler::ScenarioSampler(const config::ActorConfig& actor, uint64_t seed)
    : scenarios_(actor.mixture().begin(), actor.mixture().end()),
      by_failure_(actor.mixture_sampling() == config::ActorConfig::FAILURE_RATE),
      floor_(actor.mixture_failure_floor()),
      failure_(scenarios_.size(), 1.0),
      episodes_(scenarios_.size(), 0),
      successes_(scenarios_.size(), 0),
      rng_(seed) {
  double total = 0;
  for (size_t i = 0; i < scenarios_.size(); ++i) {
    const auto& s = scenarios_[i];
    const std::string at = "actor.mixture[" + std::to_string(i) + "]";
    DTD3_CHECK(s.static_obstacles() >= 0 && s.dynamic_obstacles() >= 0)
        << at + ": obstacle counts (" + std::to_string(s.static_obstacles()) + ", " +
               std::to_string(s.dynamic_obstacles()) + ") must be >= 0";
    DTD3_CHECK(std::isfinite(s.weight()) && s.weight() >= 0)
        << at + ".weight (" + std::to_string(s.weight()) + ") must be finite and >= 0";
    total += s.weight();
  }
  DTD3_CHECK(scenarios_.empty() || total > 0) << "actor.mixture: the weights must not all be 0";
  DTD3_CHECK(std::isfinite(floor_) && floor_ >= 0)
      << "actor.mixture_failure_floor (" + std::to_string(floor_) + ") must be >= 0";
}

double ScenarioSampler::Weight(int i) const {
  const double w = scenarios_[i].weight();
  return by_failure_ ? w * (floor_ + failure_[i]) : w;
}

double ScenarioSampler::probability(int i) const {
  double total = 0;
  for (int k = 0; k < size(); ++k) total += Weight(k);
  return total > 0 ? Weight(i) / total : 0.0;
}

int ScenarioSampler::Draw() {
  double total = 0;
  for (int k = 0; k < size(); ++k) total += Weight(k);
  double u = rng_.Uniform() * total;
  for (int k = 0; k < size(); ++k) {
    u -= Weight(k);
    if (u < 0) return k;
  }
  for (int k = size() - 1; k >= 0; --k) {  // rounding at the top end: the last one with weight
    if (Weight(k) > 0) return k;
  }
  return 0;
}

void ScenarioSampler::Record(int i, bool success) {
  ++episodes_[i];
  successes_[i] += success;
  failure_[i] = kFailureDecay * failure_[i] + (1.0 - kFailureDecay) * (success ? 0.0 : 1.0);
}

std::string ScenarioSampler::Summary() const {
  std::string out;
  char buf[160];
  for (int i = 0; i < size(); ++i) {
    const double rate = episodes_[i] > 0 ? static_cast<double>(successes_[i]) / episodes_[i] : 0.0;
    std::snprintf(buf, sizeof buf, "%s%s p %.2f success %.2f (%lld episodes)", i ? ", " : "",
                  scenarios_[i].name().c_str(), probability(i), rate, static_cast<long long>(episodes_[i]));
    out += buf;
  }
  return out;
}

}  // namespace dtd3::actor
