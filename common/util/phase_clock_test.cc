#include "common/util/phase_clock.h"

#include <gtest/gtest.h>

#include <thread>

namespace dtd3::util {
namespace {

TEST(PhaseClockTest, FractionsOfTheWindowAndWhatIsLeftAsOther) {
  PhaseClock clock({"update", "wait"});
  clock.Add(0, 0.6);
  clock.Add(1, 0.3);
  clock.Add(1, -5);  // a clock step backwards adds nothing
  const PhaseClock::Fractions f = clock.Take(1.0);
  ASSERT_EQ(f.phase.size(), 2u);
  EXPECT_DOUBLE_EQ(f.phase[0], 0.6);
  EXPECT_DOUBLE_EQ(f.phase[1], 0.3);
  EXPECT_NEAR(f.other, 0.1, 1e-12);
  EXPECT_EQ(clock.Json(f), ",\"time_update\":0.600,\"time_wait\":0.300,\"time_other\":0.100");
  EXPECT_EQ(clock.Summary(f), "update 60% wait 30% other 10%");
  // The next window starts empty.
  const PhaseClock::Fractions next = clock.Take(2.0);
  EXPECT_EQ(next.phase[0], 0.0);
  EXPECT_EQ(next.other, 1.0);
}

TEST(PhaseClockTest, OverfullPhasesAreCappedAndAnEmptyWindowIsZero) {
  PhaseClock clock({"a", "b"});
  clock.Add(0, 3.0);
  clock.Add(1, 0.5);
  PhaseClock::Fractions f = clock.Take(1.0);
  EXPECT_EQ(f.phase[0], 1.0);
  EXPECT_EQ(f.other, 0.0);
  clock.Add(0, 1.0);
  f = clock.Take(0.0);
  EXPECT_EQ(f.phase[0], 0.0);
  EXPECT_EQ(f.other, 0.0);
}

TEST(PhaseClockTest, AScopeTimesItsLifetime) {
  PhaseClock clock({"sleep"});
  const auto start = PhaseClock::Clock::now();
  {
    auto scope = clock.Time(0);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double elapsed = std::chrono::duration<double>(PhaseClock::Clock::now() - start).count();
  const PhaseClock::Fractions f = clock.Take(elapsed);
  EXPECT_GT(f.phase[0], 0.5) << "a 20 ms sleep is most of the " << elapsed << " s window";
  EXPECT_LE(f.phase[0], 1.0);
}

}  // namespace
}  // namespace dtd3::util
