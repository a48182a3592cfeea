#include "replay_server/replay_config.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

namespace dtd3::replay {

namespace {

template <typename T>
Status Invalid(const std::string& path, T value, const std::string& rule) {
  std::ostringstream os;
  os.precision(17);
  os << path << " (" << value << ") " << rule;
  return Status::InvalidArgument(os.str());
}

}  // namespace

Status ValidateReplayConfig(const ReplayConfig& c, const std::string& prefix) {
  const std::string p = prefix.empty() ? "" : prefix + ".";
  if (c.capacity() < 1 || c.capacity() > std::numeric_limits<int32_t>::max()) {
    return Invalid(p + "capacity", c.capacity(), "must be in [1, 2147483647]");
  }
  if (!std::isfinite(c.alpha()) || c.alpha() < 0.0) return Invalid(p + "alpha", c.alpha(), "must be finite and >= 0");
  if (!(c.beta_start() >= 0.0 && c.beta_start() <= 1.0)) {
    return Invalid(p + "beta_start", c.beta_start(), "must be in [0, 1]");
  }
  if (!(c.beta_end() >= 0.0 && c.beta_end() <= 1.0)) return Invalid(p + "beta_end", c.beta_end(), "must be in [0, 1]");
  if (c.beta_anneal_samples() < 0) return Invalid(p + "beta_anneal_samples", c.beta_anneal_samples(), "must be >= 0");
  if (!std::isfinite(c.priority_eps()) || c.priority_eps() < 0.0) {
    return Invalid(p + "priority_eps", c.priority_eps(), "must be finite and >= 0");
  }
  if (c.min_size_to_sample() < 1 || c.min_size_to_sample() > c.capacity()) {
    return Invalid(p + "min_size_to_sample", c.min_size_to_sample(),
                   "must be in [1, " + p + "capacity (" + std::to_string(c.capacity()) + ")]");
  }
  const double spi = c.samples_per_insert();
  if (!std::isfinite(spi) || spi < 0.0) return Invalid(p + "samples_per_insert", spi, "must be finite and >= 0");
  const double buffer = c.samples_per_insert_error_buffer();
  if (!std::isfinite(buffer) || buffer < 0.0) {
    return Invalid(p + "samples_per_insert_error_buffer", buffer, "must be finite and >= 0");
  }
  if (spi > 0.0 && buffer < (spi + 1.0) / 2.0) {
    std::ostringstream rule;
    rule << "must be >= (" << p << "samples_per_insert + 1) / 2 = " << (spi + 1.0) / 2.0
         << ", or one insert or sample could never proceed";
    return Invalid(p + "samples_per_insert_error_buffer", buffer, rule.str());
  }
  if (!std::isfinite(c.snapshot_every_s()) || c.snapshot_every_s() < 0.0) {
    return Invalid(p + "snapshot_every_s", c.snapshot_every_s(), "must be finite and >= 0 (0 = only on a clean stop)");
  }
  return Status::Ok();
}

}  // namespace dtd3::replay
