#include "common/dds/wire_checks.h"

#include <cctype>
#include <cmath>

namespace dtd3::dds {

BatchShapeCheck CheckTransitionBatchShape(const wire::TransitionBatch& m, const TransitionLayout& layout,
                                          int64_t capacity) {
  BatchShapeCheck c;
  if (m.layout_hash() != layout.Hash()) {
    c.verdict = BatchShape::kLayoutHash;
    c.detail = "actor " + std::to_string(m.actor_id()) + " layout hash " + std::to_string(m.layout_hash()) +
               " != " + std::to_string(layout.Hash());
    return c;
  }
  if (m.obs_dim() != layout.obs_dim || m.act_dim() != layout.act_dim) {
    c.verdict = BatchShape::kDimensions;
    c.detail = "actor " + std::to_string(m.actor_id()) + " dims (" + std::to_string(m.obs_dim()) + ", " +
               std::to_string(m.act_dim()) + ") != (" + std::to_string(layout.obs_dim) + ", " +
               std::to_string(layout.act_dim) + ")";
    return c;
  }
  const size_t n = m.count();
  if (n == 0 || m.data().size() != n * layout.floats_per_item() ||
      m.flags().size() != n * TransitionLayout::kFlagsPerItem || n > static_cast<size_t>(capacity)) {
    c.verdict = BatchShape::kSize;
    c.detail = "actor " + std::to_string(m.actor_id()) + " count " + std::to_string(n) + " with " +
               std::to_string(m.data().size()) + " floats and " + std::to_string(m.flags().size()) + " flags";
  }
  return c;
}

bool EpisodeReportOk(const wire::EpisodeReport& e) {
  // Written so that NaN fails every comparison.
  return e.layout_hash() == kEpisodeReportVersion && e.episode_cost() >= 0 &&
         e.episode_cost() <= kMaxEpisodeMagnitude && std::fabs(e.episode_return()) <= kMaxEpisodeMagnitude;
}

bool KnownStatusRole(const std::string& role) { return role == "actor" || role == "learner" || role == "replay"; }

bool StatusIsOurs(const wire::Status& s) {
  const std::string& j = s.json();
  return KnownStatusRole(s.role()) && j.size() >= 2 && j.front() == '{' && j.back() == '}' &&
         j.find('\n') == std::string::npos;
}

std::string SanitizeHost(const std::string& host) {
  std::string out = host;
  for (char& ch : out) ch = (std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-') ? ch : '_';
  return out;
}

std::string StatusMetricsLine(const wire::Status& s) {
  return "{\"time_ns\":" + std::to_string(s.time_ns()) + ",\"role\":\"" + s.role() +
         "\",\"id\":" + std::to_string(s.id()) + ",\"host\":\"" + SanitizeHost(s.host()) +
         "\",\"pid\":" + std::to_string(s.pid()) + ",\"incarnation\":" + std::to_string(s.incarnation()) +
         ",\"seq_no\":" + std::to_string(s.seq_no()) + ",\"status\":" + s.json() + "}\n";
}

}  // namespace dtd3::dds
