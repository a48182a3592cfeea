// WeightsVersionGate: which received weights bundle versions an actor takes
// (idl/wire.idl Weights; docs/ARCHITECTURE.md, "Weights"). Transport-free.
//
// A bundle version is (learner incarnation, counter), compared in that
// order. The gate answers, for each bundle offered:
//   kApply        newer than the running one (a newer incarnation is a
//                 restarted learner: taken at once);
//   kAlreadyHave  the running one or older, of the running incarnation
//                 (a transient-local redelivery);
//   kDropOlder    of an older incarnation (a late message of a previous
//                 learner life): dropped and counted.
// Recovery from a version that ran ahead (a forged message with a huge
// incarnation or counter, or a learner restarted on a host whose clock is
// behind): when the running version has not been followed by a newer one
// for `follow_back_after_s` while one stream (one incarnation) kept
// offering at least kFollowBackVersions increasing versions that the rule
// above refused, its newest is applied (kFollowBack) and the actor follows
// that stream from then on. A genuine learner publishes every
// learner.publish_every_updates updates, so a stream that is alive wins
// over a version that is never followed up. (A writer that keeps
// publishing ever newer versions is not stopped by this: that is secure
// mode's job, docs/SECURITY.md.)
// Not thread-safe.
#ifndef DTD3_ACTOR_WEIGHTS_VERSION_GATE_H_
#define DTD3_ACTOR_WEIGHTS_VERSION_GATE_H_

#include <cstdint>

namespace dtd3::actor {

class WeightsVersionGate {
 public:
  static constexpr int kFollowBackVersions = 3;
  enum class Decision { kApply, kFollowBack, kAlreadyHave, kDropOlder };

  explicit WeightsVersionGate(double follow_back_after_s = 3.0) : follow_back_after_s_(follow_back_after_s) {}

  // A bundle (incarnation, version) arriving at time now_s (seconds on any
  // monotonic clock). The caller applies it on kApply and kFollowBack and
  // then calls Applied; a bundle that fails its content checks is not
  // Applied and does not count as the running one.
  Decision Offer(uint64_t incarnation, uint64_t version, double now_s);
  void Applied(uint64_t incarnation, uint64_t version, double now_s);

  uint64_t incarnation() const { return incarnation_; }
  uint64_t version() const { return version_; }
  bool has_version() const { return has_version_; }

 private:
  const double follow_back_after_s_;
  bool has_version_ = false;
  uint64_t incarnation_ = 0, version_ = 0;
  double applied_at_s_ = 0;
  // The refused stream seen most recently since the last apply.
  uint64_t refused_incarnation_ = 0, refused_version_ = 0;
  int refused_increasing_ = 0;
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_WEIGHTS_VERSION_GATE_H_
