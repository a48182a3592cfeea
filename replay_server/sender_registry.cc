#include "replay_server/sender_registry.h"

namespace dtd3::replay {

SenderRegistry::Stored SenderRegistry::OnStored(uint32_t actor_id, uint64_t incarnation, const std::string& host,
                                                uint32_t pid, uint64_t n, Clock::time_point now) {
  Stored result;
  const auto key = std::make_pair(actor_id, incarnation);
  auto it = senders_.find(key);
  if (it == senders_.end()) {
    result.new_sender = true;
    ++seen_;
    // Same actor id, other incarnations: they sit next to each other in the map.
    for (auto o = senders_.lower_bound({actor_id, 0}); o != senders_.end() && o->first.first == actor_id; ++o) {
      const Sender& s = o->second;
      if (now - s.last_seen > live_window_) continue;
      if (!result.has_other || s.last_seen > result.other.last_seen) {
        result.has_other = true;
        result.other = s;
      }
    }
    Sender s;
    s.actor_id = actor_id;
    s.incarnation = incarnation;
    s.host = host;
    s.pid = pid;
    s.first_seen = now;
    it = senders_.emplace(key, std::move(s)).first;
  }
  it->second.inserts += n;
  it->second.last_seen = now;
  inserts_by_actor_[actor_id] += n;
  return result;
}

uint64_t SenderRegistry::Live(Clock::time_point now) const {
  uint64_t live = 0;
  for (const auto& [key, s] : senders_) live += now - s.last_seen <= live_window_ ? 1 : 0;
  return live;
}

void SenderRegistry::Forget(Clock::time_point now) {
  for (auto it = senders_.begin(); it != senders_.end();) {
    it = now - it->second.last_seen > forget_after_ ? senders_.erase(it) : std::next(it);
  }
}

}  // namespace dtd3::replay
