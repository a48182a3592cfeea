// fuzz_insert_credit: one InsertCredit payload through the actor's path
// (actor_service.cc PollCredits): CDR decode, dds::InsertCreditOk, then
// the InsertCreditGate (actor/insert_credit_gate.h) with a few amounts of
// unsent transitions.
// Contracts: no overflow (UBSan), and a fresh unlimited credit never
// stops the actor.
#include <chrono>

#include "actor/insert_credit_gate.h"
#include "common/dds/wire_checks.h"
#include "idl/dds/wirePubSubTypes.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wire::InsertCredit c;
  if (!fuzz::DecodeCdr<wire::InsertCreditPubSubType>(data, size, &c)) return 0;
  if (!dds::InsertCreditOk(c)) return 0;
  const auto now = actor::InsertCreditGate::Clock::now();
  for (int64_t unsent : {int64_t{0}, int64_t{1}, int64_t{1} << 40}) {
    actor::InsertCreditGate gate;
    gate.OnCredit(c.headroom(), c.senders(), unsent, now);
    gate.OnProduced(16);
    const bool may = gate.MayStep(now);
    if (c.headroom() >= actor::InsertCreditGate::kUnlimitedHeadroom) DTD3_FUZZ_ASSERT(may);
  }
  return 0;
}
