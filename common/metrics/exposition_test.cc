#include "common/metrics/exposition.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace dtd3::metrics {
namespace {

TEST(ExpositionTest, KnownRegistryRendersToExactText) {
  Registry r;
  r.SetCommonLabels({{"role", "replay"}, {"id", "0"}, {"host", "h1"}, {"incarnation", "7"}});
  r.Set("dtd3_replay_items", MetricType::kGauge, "Items in the table.", 12);
  r.Set("dtd3_replay_inserted_total", MetricType::kCounter, "Transitions stored.", 42);
  r.Set("dtd3_replay_rejected_total", MetricType::kCounter, "Rejected, by reason.", 3, {{"reason", "size"}});
  r.Set("dtd3_replay_rejected_total", MetricType::kCounter, "Rejected, by reason.", 0, {{"reason", "layout_hash"}});
  r.Set("dtd3_replay_inserted_total", MetricType::kCounter, "Transitions stored.", 43);  // set, not added
  EXPECT_EQ(r.Render(),
            "# HELP dtd3_replay_inserted_total Transitions stored.\n"
            "# TYPE dtd3_replay_inserted_total counter\n"
            "dtd3_replay_inserted_total{role=\"replay\",id=\"0\",host=\"h1\",incarnation=\"7\"} 43\n"
            "# HELP dtd3_replay_items Items in the table.\n"
            "# TYPE dtd3_replay_items gauge\n"
            "dtd3_replay_items{role=\"replay\",id=\"0\",host=\"h1\",incarnation=\"7\"} 12\n"
            "# HELP dtd3_replay_rejected_total Rejected, by reason.\n"
            "# TYPE dtd3_replay_rejected_total counter\n"
            "dtd3_replay_rejected_total{role=\"replay\",id=\"0\",host=\"h1\",incarnation=\"7\",reason=\"layout_hash\"} 0\n"
            "dtd3_replay_rejected_total{role=\"replay\",id=\"0\",host=\"h1\",incarnation=\"7\",reason=\"size\"} 3\n");
}

TEST(ExpositionTest, NoLabelsRendersBareName) {
  Registry r;
  EXPECT_EQ(r.Render(), "");
  r.Set("x", MetricType::kGauge, "", 1.5);
  EXPECT_EQ(r.Render(), "# HELP x \n# TYPE x gauge\nx 1.5\n");
}

TEST(ExpositionTest, EscapesLabelValuesAndHelp) {
  EXPECT_EQ(EscapeLabelValue("a\\b\"c\nd"), "a\\\\b\\\"c\\nd");
  EXPECT_EQ(EscapeHelp("a\\b\"c\nd"), "a\\\\b\"c\\nd");
  Registry r;
  r.SetCommonLabels({{"host", "we\"ird\\host\n"}});
  r.Set("m", MetricType::kGauge, "line1\nline2", 1);
  EXPECT_EQ(r.Render(), "# HELP m line1\\nline2\n# TYPE m gauge\nm{host=\"we\\\"ird\\\\host\\n\"} 1\n");
}

TEST(ExpositionTest, FormatsValues) {
  EXPECT_EQ(FormatValue(0), "0");
  EXPECT_EQ(FormatValue(-3), "-3");
  EXPECT_EQ(FormatValue(1751234567890123.0), "1751234567890123");
  EXPECT_EQ(FormatValue(0.25), "0.25");
  EXPECT_EQ(FormatValue(0.1), "0.10000000000000001");
  EXPECT_EQ(FormatValue(1e300), "1.0000000000000001e+300");
  EXPECT_EQ(FormatValue(std::numeric_limits<double>::quiet_NaN()), "NaN");
  EXPECT_EQ(FormatValue(std::numeric_limits<double>::infinity()), "+Inf");
  EXPECT_EQ(FormatValue(-std::numeric_limits<double>::infinity()), "-Inf");
}

TEST(ExpositionTest, ValidatesNames) {
  EXPECT_TRUE(IsValidMetricName("dtd3_replay_items"));
  EXPECT_TRUE(IsValidMetricName("a:b_c1"));
  EXPECT_FALSE(IsValidMetricName("1abc"));
  EXPECT_FALSE(IsValidMetricName("a-b"));
  EXPECT_FALSE(IsValidMetricName(""));
  EXPECT_TRUE(IsValidLabelName("reason"));
  EXPECT_FALSE(IsValidLabelName("a:b"));
}

TEST(ExpositionDeathTest, CounterWithoutTotalIsABug) {
  Registry r;
  EXPECT_DEATH(r.Set("dtd3_replay_inserted", MetricType::kCounter, "", 1), "needs _total");
  EXPECT_DEATH(r.Set("bad-name", MetricType::kGauge, "", 1), "metric name");
  r.Set("m", MetricType::kGauge, "h", 1);
  EXPECT_DEATH(r.Set("m", MetricType::kGauge, "other help", 1), "redeclared");
}

}  // namespace
}  // namespace dtd3::metrics
