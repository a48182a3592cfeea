#include "actor/insert_credit_gate.h"

#include <gtest/gtest.h>

namespace dtd3::actor {
namespace {

using Clock = InsertCreditGate::Clock;
using std::chrono::milliseconds;

TEST(InsertCreditGateTest, NoCreditOrAnUnlimitedOneNeverHoldsTheActorBack) {
  InsertCreditGate gate;
  const auto t0 = Clock::now();
  EXPECT_TRUE(gate.MayStep(t0));
  gate.OnCredit(InsertCreditGate::kUnlimitedHeadroom, 2, 0, t0);
  gate.OnProduced(1'000'000);
  EXPECT_TRUE(gate.MayStep(t0));
  EXPECT_FALSE(gate.limited());
}

TEST(InsertCreditGateTest, EachActorSpendsItsShareMinusWhatItHoldsUnsent) {
  InsertCreditGate gate;
  const auto t0 = Clock::now();
  gate.OnCredit(100, 2, 10, t0);  // share 50, 10 of it already produced
  EXPECT_EQ(gate.budget(), 40);
  gate.OnProduced(32);
  EXPECT_TRUE(gate.MayStep(t0));
  gate.OnProduced(8);
  EXPECT_FALSE(gate.MayStep(t0 + milliseconds(10)));
  gate.OnCredit(16, 2, 0, t0 + milliseconds(20));  // the learner sampled: room again
  EXPECT_TRUE(gate.MayStep(t0 + milliseconds(20)));
  gate.OnCredit(0, 0, 0, t0 + milliseconds(40));  // no senders yet counts as one
  EXPECT_FALSE(gate.MayStep(t0 + milliseconds(40)));
}

TEST(InsertCreditGateTest, AStaleCreditIsIgnored) {
  InsertCreditGate gate(milliseconds(500));
  const auto t0 = Clock::now();
  gate.OnCredit(0, 1, 0, t0);
  EXPECT_FALSE(gate.MayStep(t0 + milliseconds(499)));
  EXPECT_TRUE(gate.MayStep(t0 + milliseconds(501)));  // replay server gone: do not wait forever
}

}  // namespace
}  // namespace dtd3::actor
