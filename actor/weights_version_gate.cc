#include "actor/weights_version_gate.h"

namespace dtd3::actor {

WeightsVersionGate::Decision WeightsVersionGate::Offer(uint64_t incarnation, uint64_t version, double now_s) {
  if (!has_version_ || incarnation > incarnation_ || (incarnation == incarnation_ && version > version_)) {
    return Decision::kApply;
  }
  if (incarnation == incarnation_ && version == version_) return Decision::kAlreadyHave;
  // Refused as older: is it a live stream while the running version went silent?
  if (refused_increasing_ > 0 && incarnation == refused_incarnation_ && version > refused_version_) {
    ++refused_increasing_;
  } else if (refused_increasing_ == 0 || incarnation != refused_incarnation_ || version != refused_version_) {
    refused_increasing_ = 1;
  }
  refused_incarnation_ = incarnation;
  refused_version_ = version;
  if (refused_increasing_ >= kFollowBackVersions && now_s - applied_at_s_ >= follow_back_after_s_) {
    return Decision::kFollowBack;
  }
  return incarnation == incarnation_ ? Decision::kAlreadyHave : Decision::kDropOlder;
}

void WeightsVersionGate::Applied(uint64_t incarnation, uint64_t version, double now_s) {
  has_version_ = true;
  incarnation_ = incarnation;
  version_ = version;
  applied_at_s_ = now_s;
  refused_increasing_ = 0;
}

}  // namespace dtd3::actor
