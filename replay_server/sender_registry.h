// SenderRegistry: the actor processes a replay server stores transitions
// from, one entry per process identity (actor_id, incarnation), with the
// host and pid the process reports (idl/wire.idl, "Process identity").
//
// Two processes with the same --actor-id (an actor restarted by launch, or
// the same id started on two hosts) are two senders: both are counted, each
// with its own insert count and sequence state (SequenceTracker is keyed
// the same way). Per-actor-id totals add them up. OnStored says when a new
// sender shares its actor id with one still live, so the service can log it
// (a restart on the same host; a duplicate id on another host).
//
// A sender is live while it stored something within `live_window`; the
// live count is what the insert credits divide the headroom by, so a
// killed actor stops taking a share once it falls silent. Senders silent
// for `forget_after` are dropped (their inserts stay in the per-actor-id
// totals), which keeps a long run with many restarts bounded.
//
// Not thread-safe (the service guards it with a mutex). O(log senders) per
// call except Live / Forget / InsertsByActor, O(senders).
#ifndef DTD3_REPLAY_SERVER_SENDER_REGISTRY_H_
#define DTD3_REPLAY_SERVER_SENDER_REGISTRY_H_

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

namespace dtd3::replay {

class SenderRegistry {
 public:
  using Clock = std::chrono::steady_clock;

  struct Sender {
    uint32_t actor_id = 0;
    uint64_t incarnation = 0;
    std::string host;
    uint32_t pid = 0;
    uint64_t inserts = 0;
    Clock::time_point first_seen{};
    Clock::time_point last_seen{};
  };

  struct Stored {
    bool new_sender = false;
    // For a new sender: whether another sender with the same actor id is
    // live, and which (the one seen last).
    bool has_other = false;
    Sender other;
  };

  explicit SenderRegistry(std::chrono::milliseconds live_window = std::chrono::seconds(5),
                          std::chrono::milliseconds forget_after = std::chrono::seconds(120))
      : live_window_(live_window), forget_after_(forget_after) {}

  // `n` transitions of this sender were stored at `now`.
  Stored OnStored(uint32_t actor_id, uint64_t incarnation, const std::string& host, uint32_t pid, uint64_t n,
                  Clock::time_point now);

  // Senders that stored something within the live window before `now`.
  uint64_t Live(Clock::time_point now) const;
  // Every sender seen so far, forgotten ones included.
  uint64_t seen() const { return seen_; }
  // Drops senders silent for longer than forget_after.
  void Forget(Clock::time_point now);

  // Stored transitions per actor id, every incarnation and host added up.
  const std::map<uint32_t, uint64_t>& inserts_by_actor() const { return inserts_by_actor_; }
  // Senders remembered now, keyed by (actor_id, incarnation).
  const std::map<std::pair<uint32_t, uint64_t>, Sender>& senders() const { return senders_; }

 private:
  const std::chrono::milliseconds live_window_;
  const std::chrono::milliseconds forget_after_;
  std::map<std::pair<uint32_t, uint64_t>, Sender> senders_;
  std::map<uint32_t, uint64_t> inserts_by_actor_;
  uint64_t seen_ = 0;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SENDER_REGISTRY_H_
