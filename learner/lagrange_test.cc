#include "learner/lagrange.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/config.pb.h"

namespace dtd3::learner {
namespace {

config::LagrangeConfig Dual(double lr = 0.01) {
  config::LagrangeConfig c;
  c.set_mode(config::LagrangeConfig::DUAL);
  c.set_lr(lr);
  c.set_window_episodes(5);
  return c;
}

config::LagrangeConfig Pid(double kp = 0.1, double ki = 0.01, double kd = 0.5) {
  config::LagrangeConfig c;
  c.set_mode(config::LagrangeConfig::PID);
  c.set_kp(kp);
  c.set_ki(ki);
  c.set_kd(kd);
  c.set_ema_decay(0.9);
  c.set_d_delay(10);
  c.set_window_episodes(5);
  return c;
}

TEST(LagrangeTest, WindowedCostIsTheMeanOfTheLastEpisodes) {
  LagrangeMultiplier m(Dual());
  EXPECT_EQ(m.windowed_cost(), 0.0);
  m.AddEpisode(4);
  EXPECT_DOUBLE_EQ(m.windowed_cost(), 4.0);
  for (double c : {6.0, 8.0, 10.0, 12.0, 14.0}) m.AddEpisode(c);  // window 5: 6..14
  EXPECT_DOUBLE_EQ(m.windowed_cost(), 10.0);
  for (int i = 0; i < 23; ++i) m.AddEpisode(1.0);
  EXPECT_DOUBLE_EQ(m.windowed_cost(), 1.0);
  EXPECT_EQ(m.episodes(), 29);
  EXPECT_EQ(m.cost_limit(), 10.0);  // the schema default
}

TEST(LagrangeTest, DualAscentIsAClippedIntegralOfTheViolation) {
  LagrangeMultiplier m(Dual(0.01));
  m.AddEpisode(30);  // J_c 30, D 20
  EXPECT_DOUBLE_EQ(m.lambda(), 0.2);
  m.AddEpisode(10);  // J_c 20, D 10
  EXPECT_DOUBLE_EQ(m.lambda(), 0.3);
  for (int i = 0; i < 3; ++i) m.AddEpisode(10);  // J_c 50/3, 15, 14
  EXPECT_NEAR(m.lambda(), 0.3 + 0.01 * (20.0 / 3 + 5 + 4), 1e-12);
}

// Above the limit lambda rises, below it decays to 0 and stays there, and it
// never leaves [0, lambda_max] even for absurd costs.
void CheckRiseDecayAndBounds(const config::LagrangeConfig& config) {
  LagrangeMultiplier m(config);
  const std::string mode = config::LagrangeConfig::Mode_Name(config.mode());
  double previous = m.lambda();
  for (int i = 0; i < 100; ++i) {
    m.AddEpisode(25);
    EXPECT_GE(m.lambda(), previous) << mode << " episode " << i;
    previous = m.lambda();
  }
  EXPECT_GT(m.lambda(), 0.5) << mode;
  int zero_from = -1;
  for (int i = 0; i < 400; ++i) {
    m.AddEpisode(2);
    if (m.lambda() == 0 && zero_from < 0) zero_from = i;
    if (zero_from >= 0) {
      EXPECT_EQ(m.lambda(), 0.0) << mode << " left 0 at episode " << i;
    }
  }
  EXPECT_GE(zero_from, 0) << mode << ": lambda never reached 0, ended at " << m.lambda();
  for (int i = 0; i < 500; ++i) {
    m.AddEpisode(i % 2 ? 1e9 : 0);
    EXPECT_GE(m.lambda(), 0.0) << mode;
    EXPECT_LE(m.lambda(), m.lambda_max()) << mode;
  }
  for (int i = 0; i < 200; ++i) m.AddEpisode(1e9);
  EXPECT_EQ(m.lambda(), m.lambda_max()) << mode;
}

TEST(LagrangeTest, DualRisesAboveTheLimitDecaysToZeroBelowItAndStaysBounded) { CheckRiseDecayAndBounds(Dual(0.01)); }

TEST(LagrangeTest, PidRisesAboveTheLimitDecaysToZeroBelowItAndStaysBounded) { CheckRiseDecayAndBounds(Pid()); }

// A closed loop: the policy's "caution" s follows lambda with a lag
// (s <- s + 0.05 (lambda - s) per episode), and an episode costs
// max(0, 30 - 10 s), so the limit 10 is met at lambda* = 2. Starting at
// lambda 0, both controllers settle at lambda*; the integral alone (dual
// ascent) swings past it, the PID's proportional and derivative terms damp
// the swing. The integral gain is the same (ki = lr = 0.01).
struct Overshoot {
  double cost_above = 0;  // max cost - limit after the cost first met the limit
  double cost_below = 0;  // limit - min cost after that
  double lambda_final = 0;
};

Overshoot RunPlant(const config::LagrangeConfig& config) {
  LagrangeMultiplier m(config);
  double caution = 0;
  bool met = false;
  Overshoot o;
  for (int k = 0; k < 3000; ++k) {
    const double cost = std::max(0.0, 30 - 10 * caution);
    met = met || cost <= m.cost_limit();
    if (met) {
      o.cost_above = std::max(o.cost_above, cost - m.cost_limit());
      o.cost_below = std::max(o.cost_below, m.cost_limit() - cost);
    }
    m.AddEpisode(cost);
    caution += 0.05 * (m.lambda() - caution);
  }
  o.lambda_final = m.lambda();
  return o;
}

// Measured: dual ascent overshoots to 3.10 above the limit and 7.87 below it;
// the PID (kp 0.1, ki 0.01, kd 0.5) to 0.67 above and 2.90 below. Both end
// at lambda* = 2.
TEST(LagrangeTest, PidOvershootsLessThanDualAscentOnTheSameClosedLoop) {
  const Overshoot dual = RunPlant(Dual(0.01)), pid = RunPlant(Pid(0.1, 0.01, 0.5));
  std::printf("cost overshoot above / below the limit: dual %.2f / %.2f, PID %.2f / %.2f\n", dual.cost_above,
              dual.cost_below, pid.cost_above, pid.cost_below);
  EXPECT_NEAR(dual.lambda_final, 2.0, 1e-3);
  EXPECT_NEAR(pid.lambda_final, 2.0, 1e-3);
  EXPECT_GT(dual.cost_above, 2.0);
  EXPECT_LT(pid.cost_above, 0.5 * dual.cost_above);
  EXPECT_LT(pid.cost_below, 0.5 * dual.cost_below);
}

TEST(LagrangeTest, StateRoundTripContinuesBitIdentically) {
  for (const auto& config : {Dual(0.02), Pid()}) {
    LagrangeMultiplier a(config), b(config);
    for (int i = 0; i < 13; ++i) a.AddEpisode(3.0 * (i % 7) + 0.1 * i);
    ASSERT_TRUE(b.SetState(a.State()).ok());
    EXPECT_EQ(b.State(), a.State());
    for (int i = 0; i < 40; ++i) {
      a.AddEpisode(17.0 / (i + 1));
      b.AddEpisode(17.0 / (i + 1));
      ASSERT_EQ(a.lambda(), b.lambda()) << i;
      ASSERT_EQ(a.windowed_cost(), b.windowed_cost()) << i;
    }
    EXPECT_EQ(b.State(), a.State());
  }
}

// Found by fuzz_episode_report (docs/FUZZING.md): three episodes of cost
// 1e308 overflowed the window sum and the PID EMAs to inf, which pinned
// lambda at lambda_max for good and made the state unloadable (SetState
// refuses non-finite values). Costs above kMaxEpisodeCost are refused; at
// the bound the state stays finite and round-trips.
TEST(LagrangeTest, HugeCostsAreRefusedAndTheBoundKeepsTheStateFinite) {
  for (const auto& config : {Dual(0.02), Pid()}) {
    LagrangeMultiplier m(config);
    EXPECT_DEATH(m.AddEpisode(1e308), "check failed");
    EXPECT_DEATH(m.AddEpisode(LagrangeMultiplier::kMaxEpisodeCost * 1.5), "check failed");
    EXPECT_EQ(m.episodes(), 0);
    for (int i = 0; i < 12; ++i) m.AddEpisode(LagrangeMultiplier::kMaxEpisodeCost);
    for (double v : m.State()) ASSERT_TRUE(std::isfinite(v));
    EXPECT_EQ(m.lambda(), m.lambda_max());
    LagrangeMultiplier resumed(config);
    ASSERT_TRUE(resumed.SetState(m.State()).ok());
    for (int i = 0; i < 400; ++i) m.AddEpisode(0.0);
    EXPECT_LT(m.lambda(), m.lambda_max()) << "recovers once the costs are back below the limit";
  }
}

TEST(LagrangeTest, SetStateRejectsAStateOfAnotherShape) {
  LagrangeMultiplier pid(Pid());
  LagrangeMultiplier dual(Dual());
  EXPECT_EQ(dual.SetState(pid.State()).code(), util::StatusCode::kDataLoss);
  config::LagrangeConfig longer = Pid();
  longer.set_window_episodes(6);
  const util::Status st = LagrangeMultiplier(longer).SetState(pid.State());
  ASSERT_FALSE(st.ok()) << "accepted a window-5 state into a window-6 multiplier";
  EXPECT_NE(st.message().find("window_episodes"), std::string::npos) << st;
  std::vector<double> bad = pid.State();
  const double lambda_before = pid.lambda();
  bad[4] = -1;  // lambda
  EXPECT_EQ(pid.SetState(bad).code(), util::StatusCode::kDataLoss);
  EXPECT_EQ(pid.lambda(), lambda_before);  // nothing changed
  bad.pop_back();
  EXPECT_EQ(pid.SetState(bad).code(), util::StatusCode::kDataLoss);
}

TEST(LagrangeTest, RejectsBadConfigurationAndBadCosts) {
  config::LagrangeConfig c = Pid();
  c.set_ema_decay(1.0);
  EXPECT_DEATH(LagrangeMultiplier m(c), "agent.lagrange.ema_decay \\(1\\) must be in \\[0, 1\\)");
  c = Dual();
  c.set_lambda_init(-1);
  EXPECT_DEATH(LagrangeMultiplier m(c), "check failed");
  LagrangeMultiplier m(Dual());
  EXPECT_DEATH(m.AddEpisode(-1), "check failed");
  EXPECT_DEATH(m.AddEpisode(std::nan("")), "check failed");
  EXPECT_EQ(m.episodes(), 0);
}

TEST(LagrangeTest, LambdaStartsAtLambdaInitInBothModes) {
  config::LagrangeConfig d = Dual(), p = Pid();
  d.set_lambda_init(1.5);
  p.set_lambda_init(1.5);
  EXPECT_EQ(LagrangeMultiplier(d).lambda(), 1.5);
  EXPECT_EQ(LagrangeMultiplier(p).lambda(), 1.5);
  LagrangeMultiplier pid(p);
  pid.AddEpisode(10);  // at the limit: P = D = 0, I unchanged
  EXPECT_DOUBLE_EQ(pid.lambda(), 1.5);
}

}  // namespace
}  // namespace dtd3::learner
