#include "common/plot/metrics_series.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace dtd3::plot {
namespace {

RunMetrics Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseMetrics(in, "run/metrics.jsonl");
}

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const MetricsError& e) {
    return e.what();
  }
  return "(no error)";
}

// Two actors, a learner and a replay server, one line out of time order
// (line 7 belongs between lines 4 and 5), one line that is not a status.
constexpr const char* kMetrics =
    R"({"time_ns":1000,"role":"actor","id":0,"status":{"env_steps":100,"env_steps_per_s":50.0,"episodes":1}}
{"time_ns":1100,"role":"actor","id":1,"status":{"env_steps":200,"env_steps_per_s":60.0,"episodes":0}}
{"time_ns":1200,"role":"learner","id":0,"status":{"updates":0,"updates_per_s":0.0,"mean_q":0,"episodes":0,"episode_return":0.000,"success_rate":0.000}}
{"time_ns":1300,"role":"replay","id":0,"status":{"size":10,"inserts_per_s":20}}
{"time_ns":2000,"role":"actor","id":0,"status":{"env_steps":400,"env_steps_per_s":70.0,"episodes":3}}
{"time_ns":2100,"role":"learner","id":0,"status":{"updates":50,"updates_per_s":25.5,"mean_q":-3.5,"episodes":2,"episode_return":12.5,"success_rate":0.5,"collision_rate":0.5}}
{"time_ns":1500,"role":"actor","id":1,"status":{"env_steps":300,"env_steps_per_s":65.0,"episodes":1}}

{"hello":"world"}
)";

TEST(MetricsSeriesTest, CountsRecordsAndSkippedLines) {
  const RunMetrics m = Parse(kMetrics);
  EXPECT_EQ(m.lines, 8);  // the blank line is not counted
  EXPECT_EQ(m.actor_records, 4);
  EXPECT_EQ(m.learner_records, 2);
  EXPECT_EQ(m.replay_records, 1);
  EXPECT_EQ(m.skipped, 1);
  EXPECT_EQ(m.first_skipped_line, 9);
  EXPECT_EQ(m.first_skipped_reason, "no numeric \"time_ns\"");
  EXPECT_EQ(m.total_env_steps, 700);
}

TEST(MetricsSeriesTest, XAxisIsTheSumOfEachActorsLatestEnvStepsInTimeOrder) {
  const RunMetrics m = Parse(kMetrics);
  // Actor records in time order: a0 100, a1 200, a1 300 (t=1500), a0 400.
  const Series& steps = m.actor_sum.at("env_steps");
  EXPECT_EQ(steps.x, (std::vector<double>{100, 300, 400, 700}));
  EXPECT_EQ(steps.y, steps.x);
  const Series& rate = m.actor_sum.at("env_steps_per_s");
  EXPECT_EQ(rate.x, (std::vector<double>{100, 300, 400, 700}));
  EXPECT_EQ(rate.y, (std::vector<double>{50, 110, 115, 135}));
  EXPECT_EQ(m.actor_sum.at("episodes").y, (std::vector<double>{1, 1, 2, 4}));
}

TEST(MetricsSeriesTest, LearnerSeriesAgainstTotalEnvSteps) {
  const RunMetrics m = Parse(kMetrics);
  ASSERT_EQ(m.learner.size(), 1u);
  const auto& f = m.learner.at(0);
  EXPECT_EQ(f.at("updates_per_s").x, (std::vector<double>{300, 700}));
  EXPECT_EQ(f.at("updates_per_s").y, (std::vector<double>{0, 25.5}));
  // No episode statistics while episodes == 0, no Q while updates == 0; the
  // fields are still present.
  EXPECT_EQ(f.at("episode_return").x, (std::vector<double>{700}));
  EXPECT_EQ(f.at("episode_return").y, (std::vector<double>{12.5}));
  EXPECT_EQ(f.at("success_rate").y, (std::vector<double>{0.5}));
  EXPECT_EQ(f.at("collision_rate").x, (std::vector<double>{700}));
  EXPECT_EQ(f.at("mean_q").y, (std::vector<double>{-3.5}));
  EXPECT_EQ(f.count("timeout_rate"), 0u);
}

TEST(MetricsSeriesTest, ARestartedActorKeepsItsEarlierSteps) {
  const RunMetrics m = Parse(
      R"({"time_ns":1,"role":"actor","id":0,"status":{"env_steps":100}}
{"time_ns":2,"role":"actor","id":0,"status":{"env_steps":300}}
{"time_ns":3,"role":"actor","id":0,"status":{"env_steps":50}}
{"time_ns":4,"role":"learner","id":0,"status":{"updates_per_s":9}}
)");
  EXPECT_EQ(m.actor_sum.at("env_steps").x, (std::vector<double>{100, 300, 350}));
  EXPECT_EQ(m.learner.at(0).at("updates_per_s").x, (std::vector<double>{350}));
}

TEST(MetricsSeriesTest, SeveralLearnersAreKeptApart) {
  const RunMetrics m = Parse(
      R"({"time_ns":1,"role":"learner","id":0,"status":{"updates_per_s":1}}
{"time_ns":2,"role":"learner","id":3,"status":{"updates_per_s":2}}
)");
  ASSERT_EQ(m.learner.size(), 2u);
  EXPECT_EQ(m.learner.at(3).at("updates_per_s").y, (std::vector<double>{2}));
}

TEST(MetricsSeriesTest, AcceptsJsonSyntaxAndPrintfNonFiniteNumbers) {
  const RunMetrics m = Parse(
      R"({ "time_ns" : 5e0 , "role" : "learner", "id": 0, "status": {"note":"a\"b\u00e9\\", "list":[1,[2, {}]],)"
      R"( "x": -1.5E+3, "flag": true, "n": null, "mean_q": nan, "critic_loss": -nan, "actor_loss": inf, "updates": 7} })");
  ASSERT_EQ(m.learner_records, 1);
  const auto& f = m.learner.at(0);
  EXPECT_EQ(f.at("x").y, (std::vector<double>{-1500}));
  EXPECT_EQ(f.count("note"), 0u);  // only numbers become series
  EXPECT_EQ(f.count("flag"), 0u);
  EXPECT_TRUE(f.at("mean_q").y.empty());
  EXPECT_EQ(m.non_finite_values, 3);
}

struct SkipCase {
  std::string line;
  std::string reason;
};

void PrintTo(const SkipCase& c, std::ostream* os) { *os << c.line; }

class SkipTest : public ::testing::TestWithParam<SkipCase> {};

TEST_P(SkipTest, ValidJsonWithoutTheFieldsIsSkippedWithAReason) {
  const RunMetrics m = Parse(std::string(R"({"time_ns":1,"role":"learner","id":0,"status":{"updates":1}})") + "\n" +
                             GetParam().line + "\n");
  EXPECT_EQ(m.skipped, 1);
  EXPECT_EQ(m.first_skipped_line, 2);
  EXPECT_EQ(m.first_skipped_reason, GetParam().reason);
  EXPECT_EQ(m.learner_records, 1);
}

INSTANTIATE_TEST_SUITE_P(
    Metrics, SkipTest,
    ::testing::Values(
        SkipCase{"[1, 2]", "not a JSON object"}, SkipCase{"42", "not a JSON object"},
        SkipCase{R"({"time_ns":"soon","role":"actor","id":0,"status":{}})", "no numeric \"time_ns\""},
        SkipCase{R"({"time_ns":1,"id":0,"status":{}})", "no string \"role\""},
        SkipCase{R"({"time_ns":1,"role":"actor","id":-1,"status":{}})", "no \"id\" that is a non-negative integer"},
        SkipCase{R"({"time_ns":1,"role":"actor","id":0.5,"status":{}})", "no \"id\" that is a non-negative integer"},
        SkipCase{R"({"time_ns":1,"role":"actor","id":0,"status":[1]})", "no object \"status\""},
        SkipCase{R"({"time_ns":1,"role":"monitor","id":0,"status":{}})", "unknown role 'monitor'"},
        SkipCase{R"({"time_ns":1,"role":"actor","id":0,"status":{"episodes":3}})",
                 "actor status without a numeric \"env_steps\""}));

struct MalformedCase {
  std::string line;
  std::string what;  // substring of the message
};

void PrintTo(const MalformedCase& c, std::ostream* os) { *os << c.line; }

class MalformedTest : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedTest, NamesTheFileTheLineAndWhatIsWrong) {
  const std::string text = std::string(R"({"time_ns":1,"role":"learner","id":0,"status":{"updates":1}})") + "\n\n" +
                           GetParam().line + "\n" + R"({"time_ns":2,"role":"learner","id":0,"status":{}})" + "\n";
  const std::string error = ErrorOf(text);
  EXPECT_NE(error.find("run/metrics.jsonl line 3: malformed JSON at column "), std::string::npos) << error;
  EXPECT_NE(error.find(GetParam().what), std::string::npos) << error;
}

INSTANTIATE_TEST_SUITE_P(
    Metrics, MalformedTest,
    ::testing::Values(MalformedCase{R"({"time_ns":1,"role":"act)", "column 25: unterminated string"},
                      MalformedCase{R"({"time_ns":1,})", "column 14: expected a quoted key, found '}'"},
                      MalformedCase{"not json", "column 1: expected a value, found 'n'"},
                      MalformedCase{R"({"a":01})", "column 7: expected ',' or '}' in an object, found '1'"},
                      MalformedCase{R"({"a" 1})", "expected ':' after key \"a\""},
                      MalformedCase{R"({"a":1})"
                                    " x",
                                    "unexpected 'x' after the JSON value"},
                      MalformedCase{R"({"a":1.})", "expected a digit after '.'"},
                      MalformedCase{R"({"a":"\q"})", "unknown escape \\q"},
                      MalformedCase{R"({"a":[1,2})", "expected ',' or ']' in an array, found '}'"},
                      MalformedCase{R"({"time_ns":1)", "found end of line"},
                      MalformedCase{std::string(40, '[') + std::string(40, ']'), "nested more than 32 levels"}));

TEST(MetricsSeriesTest, EmptyInputIsAnError) {
  EXPECT_NE(ErrorOf("").find("run/metrics.jsonl: empty"), std::string::npos) << ErrorOf("");
  EXPECT_NE(ErrorOf("\n  \n").find("run/metrics.jsonl: empty"), std::string::npos);
}

TEST(MetricsSeriesTest, NoStatusAtAllIsAnError) {
  const std::string error = ErrorOf("{}\n{\"role\":\"actor\"}\n");
  EXPECT_NE(error.find("run/metrics.jsonl: none of its 2 lines is a status (first: line 1"), std::string::npos)
      << error;
}

TEST(MetricsSeriesTest, MissingFileNamesIt) {
  try {
    LoadMetricsFile("/nonexistent/metrics.jsonl");
    FAIL() << "no error";
  } catch (const MetricsError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/metrics.jsonl"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dtd3::plot
