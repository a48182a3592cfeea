#include "actor/insert_credit_gate.h"

#include <algorithm>

namespace dtd3::actor {

void InsertCreditGate::OnCredit(uint64_t headroom, uint32_t senders, int64_t unsent, Clock::time_point now) {
  have_credit_ = true;
  received_ = now;
  limited_ = headroom < kUnlimitedHeadroom;
  if (!limited_) return;
  const int64_t share = static_cast<int64_t>(headroom / std::max<uint32_t>(1, senders));
  budget_ = share - std::max<int64_t>(0, unsent);
}

bool InsertCreditGate::MayStep(Clock::time_point now) const {
  if (!have_credit_ || !limited_) return true;
  if (now - received_ > stale_after_) return true;
  return budget_ > 0;
}

}  // namespace dtd3::actor
