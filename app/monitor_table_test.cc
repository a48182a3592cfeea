#include "app/monitor_table.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dtd3::app {
namespace {

using namespace std::chrono_literals;
using Clock = MonitorTable::Clock;

ProcessStatus Learner(uint64_t incarnation, uint64_t version) {
  return {"learner", 0, "h1", 10, incarnation, 5,
          "{\"updates\":100,\"weights_incarnation\":" + std::to_string(incarnation) +
              ",\"weights_version\":" + std::to_string(version) + "}"};
}

ProcessStatus Actor(uint32_t id, const std::string& host, uint64_t policy_incarnation, uint64_t version) {
  return {"actor", id, host, 20 + id, 77, 3,
          "{\"env_steps\":10,\"policy_incarnation\":" + std::to_string(policy_incarnation) +
              ",\"policy_version\":" + std::to_string(version) + "}"};
}

TEST(MonitorTableTest, PolicyLagIsLearnerVersionMinusActorsWithinOneIncarnation) {
  MonitorTable t(0.5, 3);
  const auto t0 = Clock::now();
  t.OnStatus(Actor(0, "h1", 1000, 7), t0);
  t.OnStatus(Actor(1, "h1", 0, 0), t0);      // no weights yet
  t.OnStatus(Actor(2, "h1", 900, 40), t0);   // weights of the learner's previous life
  t.OnStatus(Actor(3, "h1", 2000, 1), t0);   // a learner incarnation newer than the one heard: unknown
  t.OnStatus(Actor(4, "h1", 1000, 12), t0);  // weights newer than the learner's last status: 0
  auto rows = t.Rows(t0);
  ASSERT_EQ(rows.size(), 5u);
  for (const auto& r : rows) EXPECT_TRUE(std::isnan(r.policy_lag)) << "no learner heard yet";

  t.OnStatus(Learner(1000, 10), t0);
  rows = t.Rows(t0);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].last.role, "learner");  // learner first, then actors by id
  EXPECT_TRUE(std::isnan(rows[0].policy_lag));
  EXPECT_EQ(rows[1].policy_lag, 3);
  EXPECT_EQ(rows[2].policy_lag, 10);
  EXPECT_EQ(rows[3].policy_lag, 10);
  EXPECT_TRUE(std::isnan(rows[4].policy_lag));
  EXPECT_EQ(rows[5].policy_lag, 0);
}

TEST(MonitorTableTest, ProcessIsLostAfterMissedPeriodsAndFoundAgain) {
  MonitorTable t(0.5, 3);  // lost when silent > 1.5 s
  const auto t0 = Clock::now();
  t.OnStatus(Learner(1, 1), t0);
  t.OnStatus(Actor(0, "h1", 1, 1), t0);
  EXPECT_FALSE(t.Rows(t0 + 1400ms)[1].lost);
  t.OnStatus(Learner(1, 2), t0 + 1400ms);
  auto rows = t.Rows(t0 + 1600ms);
  EXPECT_FALSE(rows[0].lost);
  EXPECT_TRUE(rows[1].lost);
  EXPECT_NEAR(rows[1].age_s, 1.6, 1e-9);
  t.OnStatus(Actor(0, "h1", 1, 2), t0 + 1700ms);  // it came back (or restarted)
  EXPECT_FALSE(t.Rows(t0 + 1700ms)[1].lost);
}

TEST(MonitorTableTest, SameIdOnTwoHostsIsTwoProcessesANewIncarnationReplaces) {
  MonitorTable t(1, 2);
  const auto t0 = Clock::now();
  t.OnStatus(Actor(0, "h1", 0, 0), t0);
  t.OnStatus(Actor(0, "h2", 0, 0), t0);
  EXPECT_EQ(t.Rows(t0).size(), 2u);
  ProcessStatus restarted = Actor(0, "h1", 0, 0);
  restarted.incarnation = 78;
  restarted.pid = 99;
  t.OnStatus(restarted, t0);
  const auto rows = t.Rows(t0);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].last.pid, 99u);
  EXPECT_EQ(rows[0].last.incarnation, 78u);
}

TEST(MonitorTableTest, JsonSnapshotHasEveryProcessLagAndLostFlag) {
  MonitorTable t(0.5, 2);
  const auto t0 = Clock::now();
  t.OnStatus(Learner(5, 9), t0);
  t.OnStatus(Actor(0, "h\"1", 5, 4), t0);
  t.OnStatus({"replay", 0, "h1", 30, 8, 1, "{\"inserts\":12}"}, t0);
  const std::string json = t.ToJson(t0 + 100ms);
  EXPECT_EQ(json,
            "{\"status_period_s\":0.5,\"lost_after_periods\":2,\"learner_weights_version\":9,\"max_policy_lag\":5,"
            "\"lost\":0,\"processes\":["
            "{\"role\":\"learner\",\"id\":0,\"host\":\"h1\",\"pid\":10,\"incarnation\":5,\"seq_no\":5,\"age_s\":0.100,"
            "\"lost\":false,\"status\":{\"updates\":100,\"weights_incarnation\":5,\"weights_version\":9}},"
            "{\"role\":\"replay\",\"id\":0,\"host\":\"h1\",\"pid\":30,\"incarnation\":8,\"seq_no\":1,\"age_s\":0.100,"
            "\"lost\":false,\"status\":{\"inserts\":12}},"
            "{\"role\":\"actor\",\"id\":0,\"host\":\"h\\\"1\",\"pid\":20,\"incarnation\":77,\"seq_no\":3,"
            "\"age_s\":0.100,\"lost\":false,\"policy_lag\":5,"
            "\"status\":{\"env_steps\":10,\"policy_incarnation\":5,\"policy_version\":4}}]}");
  const std::string later = t.ToJson(t0 + 2s);
  EXPECT_NE(later.find("\"lost\":3,"), std::string::npos) << later;
  EXPECT_NE(later.find("\"max_policy_lag\":null"), std::string::npos) << "lost actors do not count";
}

// Found by fuzz_status (docs/FUZZING.md): a status JSON with a newline
// inside broke `dtd3 monitor --json`'s one object per line.
TEST(MonitorTableTest, JsonSnapshotIsOneLineWhateverTheStatusHolds) {
  MonitorTable t(0.5, 2);
  const auto t0 = Clock::now();
  t.OnStatus({"replay", 0, "h1", 30, 8, 1, "{\"inserts\":12,\n\"x\":1}"}, t0);
  t.OnStatus({"learner", 0, "h\n2", 10, 5, 1, "  {\"updates\":3}\n"}, t0);
  const std::string json = t.ToJson(t0);
  EXPECT_EQ(json.find('\n'), std::string::npos) << json;
  EXPECT_NE(json.find("\"status\":null"), std::string::npos) << "the multi-line object is left out: " << json;
  EXPECT_NE(json.find("\"status\":{\"updates\":3}}"), std::string::npos) << "blanks around an object are dropped";
}

TEST(MonitorTableTest, JsonStringEscapes) {
  EXPECT_EQ(JsonString("a\"b\\c\n"), "\"a\\\"b\\\\c\\u000a\"");
}

}  // namespace
}  // namespace dtd3::app
