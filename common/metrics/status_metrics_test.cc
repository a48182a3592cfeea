#include "common/metrics/status_metrics.h"

#include <gtest/gtest.h>

namespace dtd3::metrics {
namespace {

TEST(StatusMetricsTest, ParsesFlatObjects) {
  std::vector<JsonNumberField> f;
  ASSERT_TRUE(ParseFlatJsonNumbers(R"({"a":1,"b":{"x":2.5,"y":-3e2},"s":"t\"x","n":null,"t":true,"e":{}})", &f));
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].key, "a");
  EXPECT_EQ(f[0].subkey, "");
  EXPECT_EQ(f[0].value, 1);
  EXPECT_EQ(f[1].key, "b");
  EXPECT_EQ(f[1].subkey, "x");
  EXPECT_EQ(f[1].value, 2.5);
  EXPECT_EQ(f[2].subkey, "y");
  EXPECT_EQ(f[2].value, -300);
  EXPECT_TRUE(ParseFlatJsonNumbers("{}", &f));
  EXPECT_TRUE(f.empty());
}

TEST(StatusMetricsTest, RejectsMalformedOrDeepJson) {
  std::vector<JsonNumberField> f;
  EXPECT_FALSE(ParseFlatJsonNumbers("", &f));
  EXPECT_FALSE(ParseFlatJsonNumbers("{\"a\":1", &f));
  EXPECT_FALSE(ParseFlatJsonNumbers("{\"a\":1}x", &f));
  EXPECT_FALSE(ParseFlatJsonNumbers("{\"a\":x}", &f));
  EXPECT_FALSE(ParseFlatJsonNumbers("{\"a\":{\"b\":{\"c\":1}}}", &f));
  EXPECT_FALSE(ParseFlatJsonNumbers("{\"a\":[1]}", &f));
}

TEST(StatusMetricsTest, ReplayStatusBecomesTypedLabelledSeries) {
  Registry r;
  StatusMetrics m(&r, "replay", 0, "h", 9);
  ASSERT_TRUE(m.Update(R"({"inserts_by_actor":{"0":5},"size":5,"inserts":5,"rejected_by_reason":{"size":2},)"
                       R"("inserts_by_sender":{"0/h/1/2":5},"new_field":1.5})"));
  const std::string text = r.Render();
  const std::string ids = "role=\"replay\",id=\"0\",host=\"h\",incarnation=\"9\"";
  EXPECT_NE(text.find("# TYPE dtd3_replay_inserted_total counter\ndtd3_replay_inserted_total{" + ids + "} 5\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("# TYPE dtd3_replay_items gauge\ndtd3_replay_items{" + ids + "} 5\n"), std::string::npos);
  EXPECT_NE(text.find("dtd3_replay_rejected_total{" + ids + ",reason=\"size\"} 2\n"), std::string::npos);
  EXPECT_NE(text.find("dtd3_replay_actor_inserted_total{" + ids + ",actor=\"0\"} 5\n"), std::string::npos);
  EXPECT_NE(text.find("# TYPE dtd3_replay_new_field gauge\ndtd3_replay_new_field{" + ids + "} 1.5\n"),
            std::string::npos);
  EXPECT_EQ(text.find("inserts_by_sender"), std::string::npos) << "unknown nested objects are skipped";
  EXPECT_FALSE(m.Update("not json"));
  EXPECT_EQ(r.Render(), text);
}

TEST(StatusMetricsTest, LearnerAgentMetricsAreGaugesAndNullsSkipped) {
  Registry r;
  StatusMetrics m(&r, "learner", 0, "h", 1);
  ASSERT_TRUE(m.Update(R"({"updates":10,"weights_version":3,"lambda":0.5,"alpha":null})"));
  const std::string text = r.Render();
  EXPECT_NE(text.find("# TYPE dtd3_learner_updates_total counter"), std::string::npos) << text;
  EXPECT_NE(text.find("# TYPE dtd3_learner_weights_version gauge"), std::string::npos);
  EXPECT_NE(text.find("# TYPE dtd3_learner_lambda gauge"), std::string::npos);
  EXPECT_EQ(text.find("alpha"), std::string::npos);
}

}  // namespace
}  // namespace dtd3::metrics
