// LoggedSourcePin: a dds::SourcePin (source_pin.h) with the log lines every
// service writes about it: a refused sample warned about at most once a
// second (with the count suppressed), a new writer taking over at info.
// The services' single-sender streams (insert credits at an actor, sample
// requests and priority updates at the replay server, sample batches at the
// learner) each own one.
#ifndef DTD3_COMMON_DDS_LOGGED_SOURCE_PIN_H_
#define DTD3_COMMON_DDS_LOGGED_SOURCE_PIN_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>

#include "common/dds/source_pin.h"
#include "common/util/logging.h"

namespace dtd3::dds {

class LoggedSourcePin {
 public:
  // `who` starts each line ("actor 3", "replay"); `what` names a sample
  // ("insert credit"); `owner` the role that should send them ("replay
  // server").
  LoggedSourcePin(std::string who, std::string what, std::string owner, std::chrono::milliseconds takeover_after)
      : pin_(takeover_after), who_(std::move(who)), what_(std::move(what)), owner_(std::move(owner)) {}

  SourcePin::Verdict Offer(uint64_t writer, std::chrono::nanoseconds received) {
    const SourcePin::Verdict v = pin_.Offer(writer, received);
    if (v == SourcePin::Verdict::kOtherWriter) {
      uint64_t suppressed = 0;
      if (log_.ShouldLog(&suppressed)) {
        spdlog::warn("{}: ignored a {} from a second writer while the {}'s writer is live [{} suppressed]", who_,
                     what_, owner_, suppressed);
      }
    } else if (v == SourcePin::Verdict::kNewlyPinned && pin_.takeovers() > 0) {
      spdlog::info("{}: {}s now come from a new writer (the {} restarted?)", who_, what_, owner_);
    }
    return v;
  }

  uint64_t refused() const { return pin_.refused(); }

 private:
  SourcePin pin_;
  util::RateLimitedLog log_;
  std::string who_, what_, owner_;
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_LOGGED_SOURCE_PIN_H_
