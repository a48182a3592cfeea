#include "replay_server/replay_config.h"

#include <limits>
#include <memory>

#include "common/config/config.h"
#include "common/util/check.h"
#include "replay_server/selectors/prioritized_selector.h"
#include "replay_server/selectors/uniform_selector.h"

namespace dtd3::replay {

Status ValidateReplayConfig(const ReplayConfig& c, const std::string& prefix) {
  try {
    config::ValidateReplay(c, prefix);
  } catch (const config::ConfigError& e) {
    return Status::InvalidArgument(e.what());
  }
  return Status::Ok();
}

RateLimiter::Params RateLimiterParamsFrom(const ReplayConfig& config) {
  RateLimiter::Params p;
  p.samples_per_insert = config.samples_per_insert();
  p.min_size_to_sample = config.min_size_to_sample();
  if (p.samples_per_insert == 0.0) {
    p.min_diff = -std::numeric_limits<double>::infinity();
    p.max_diff = std::numeric_limits<double>::infinity();
  } else {
    const double center = p.samples_per_insert * static_cast<double>(p.min_size_to_sample);
    p.min_diff = center - config.samples_per_insert_error_buffer();
    p.max_diff = center + config.samples_per_insert_error_buffer();
  }
  return p;
}

TableParts TablePartsFrom(const ReplayConfig& config) {
  const Status st = ValidateReplayConfig(config);
  DTD3_CHECK(st.ok()) << st.message();
  TableParts parts;
  parts.capacity = config.capacity();
  if (config.sampler() == ReplayConfig::UNIFORM) {
    parts.selector = std::make_unique<UniformSelector>(config.capacity());
  } else {
    parts.selector = std::make_unique<PrioritizedSelector>(config.capacity(), config.alpha());
  }
  parts.limiter = RateLimiterParamsFrom(config);
  parts.sampling.beta_start = config.beta_start();
  parts.sampling.beta_end = config.beta_end();
  parts.sampling.beta_anneal_samples = config.beta_anneal_samples();
  parts.sampling.priority_eps = config.priority_eps();
  parts.sampling.seed = config.seed();
  return parts;
}

}  // namespace dtd3::replay
