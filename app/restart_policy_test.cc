#include "app/restart_policy.h"

#include <gtest/gtest.h>

namespace dtd3::app {
namespace {

using Clock = RestartPolicy::Clock;
using std::chrono::milliseconds;

TEST(RestartPolicyTest, BackOffDoublesUpToTheCap) {
  RestartPolicy p(RestartOptions{10, 600.0, 0.5, 3.0});
  const Clock::time_point t0{};
  const double expected[] = {0.5, 1.0, 2.0, 3.0, 3.0};
  for (int k = 0; k < 5; ++k) {
    const auto d = p.OnDeath(t0 + milliseconds(100 * k));
    ASSERT_TRUE(d.restart) << k;
    EXPECT_EQ(d.attempt, k + 1);
    EXPECT_EQ(d.max_restarts, 10);
    EXPECT_DOUBLE_EQ(d.delay_s, expected[k]) << "restart " << k + 1;
  }
  EXPECT_EQ(p.total_restarts(), 5);
}

TEST(RestartPolicyTest, ExhaustedAfterMaxRestartsWithinTheWindow) {
  RestartPolicy p(RestartOptions{2, 60.0, 0.5, 8.0});
  const Clock::time_point t0{};
  EXPECT_TRUE(p.OnDeath(t0).restart);
  EXPECT_TRUE(p.OnDeath(t0 + milliseconds(1000)).restart);
  const auto third = p.OnDeath(t0 + milliseconds(2000));
  EXPECT_FALSE(third.restart);
  EXPECT_EQ(third.attempt, 3);
  EXPECT_EQ(third.max_restarts, 2);
  // Still exhausted while both restarts are in the window...
  EXPECT_FALSE(p.OnDeath(t0 + milliseconds(59999)).restart);
  EXPECT_EQ(p.total_restarts(), 2);
}

TEST(RestartPolicyTest, OldRestartsAreForgottenAndTheBackOffStartsOver) {
  RestartPolicy p(RestartOptions{2, 10.0, 0.5, 8.0});
  const Clock::time_point t0{};
  EXPECT_DOUBLE_EQ(p.OnDeath(t0).delay_s, 0.5);
  EXPECT_DOUBLE_EQ(p.OnDeath(t0 + milliseconds(5000)).delay_s, 1.0);
  // 10 s after the first restart it leaves the window: one slot free again.
  const auto d = p.OnDeath(t0 + milliseconds(10000));
  ASSERT_TRUE(d.restart);
  EXPECT_EQ(d.attempt, 2);
  EXPECT_DOUBLE_EQ(d.delay_s, 1.0);
  // Long after everything: the first delay again.
  const auto late = p.OnDeath(t0 + milliseconds(100000));
  ASSERT_TRUE(late.restart);
  EXPECT_EQ(late.attempt, 1);
  EXPECT_DOUBLE_EQ(late.delay_s, 0.5);
}

TEST(RestartPolicyTest, ZeroMaxRestartsNeverRestarts) {
  RestartPolicy p(RestartOptions{0, 60.0, 0.5, 8.0});
  const auto d = p.OnDeath(Clock::time_point{});
  EXPECT_FALSE(d.restart);
  EXPECT_EQ(d.attempt, 1);
  EXPECT_EQ(p.total_restarts(), 0);
}

TEST(RestartPolicyTest, ValidationNamesTheOptionAndValue) {
  EXPECT_TRUE(ValidateRestartOptions(RestartOptions{}).ok());
  EXPECT_EQ(ValidateRestartOptions(RestartOptions{-1, 60, 0.5, 8}).message(), "--max-restarts (-1) must be >= 0");
  EXPECT_EQ(ValidateRestartOptions(RestartOptions{-1, 60, 0.5, 8}).code(), util::StatusCode::kInvalidArgument);
  EXPECT_NE(ValidateRestartOptions(RestartOptions{5, 0, 0.5, 8}).message().find("--restart-window-s (0)"),
            std::string::npos);
  EXPECT_NE(ValidateRestartOptions(RestartOptions{5, 60, -1, 8}).message().find("--restart-delay-s (-1)"),
            std::string::npos);
  EXPECT_NE(ValidateRestartOptions(RestartOptions{5, 60, 2, 1}).message().find("--restart-max-delay-s (1)"),
            std::string::npos);
}

TEST(RestartPolicyDeathTest, InvalidOptionsAreABug) {
  EXPECT_DEATH(RestartPolicy(RestartOptions{-1, 60, 0.5, 8}), "max-restarts");
}

}  // namespace
}  // namespace dtd3::app
