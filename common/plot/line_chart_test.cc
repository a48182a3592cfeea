#include "common/plot/line_chart.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/plot/png_test_util.h"
#include "common/plot/run_plots.h"

namespace dtd3::plot {
namespace {

namespace fs = std::filesystem;
using testing::CountColour;
using testing::InspectPng;

// A fresh directory, removed at the end.
struct TempDir {
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("dtd3_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

LineChart Sine(int series) {
  LineChart c;
  c.title = "test: a sine";
  c.x_label = "total env steps";
  c.y_label = "value";
  for (int k = 0; k < series; ++k) {
    LineSeries s;
    s.label = "series " + std::to_string(k);
    for (int i = 0; i <= 200; ++i) {
      s.x.push_back(i * 250.0);
      s.y.push_back(std::sin(i * 0.05 + k) * 10 + k);
    }
    c.series.push_back(s);
  }
  return c;
}

TEST(NiceTicksTest, OneTwoOrFiveTimesAPowerOfTen) {
  Ticks t = NiceTicks(0, 10);
  EXPECT_DOUBLE_EQ(t.step, 2);
  EXPECT_EQ(t.values, (std::vector<double>{0, 2, 4, 6, 8, 10}));
  t = NiceTicks(0, 1, 5);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  ASSERT_EQ(t.values.size(), 6u);
  EXPECT_NEAR(t.values.back(), 1.0, 1e-12);
  t = NiceTicks(-3.7, 12.1);
  EXPECT_DOUBLE_EQ(t.step, 2);
  EXPECT_EQ(t.values, (std::vector<double>{-2, 0, 2, 4, 6, 8, 10, 12}));
  t = NiceTicks(-3.7, 12.1, 3);
  EXPECT_DOUBLE_EQ(t.step, 5);
  EXPECT_EQ(t.values, (std::vector<double>{0, 5, 10}));
  t = NiceTicks(0, 48000);
  EXPECT_DOUBLE_EQ(t.step, 10000);
  EXPECT_EQ(t.values.size(), 5u);
}

TEST(NiceTicksTest, DegenerateAndExtremeRangesStayBounded) {
  EXPECT_EQ(NiceTicks(3, 3).values.size(), 2u);
  EXPECT_LE(NiceTicks(1e18, 1e18 + 4096).values.size(), 26u);
  EXPECT_LE(NiceTicks(-1e308, 1e308).values.size(), 26u);
  EXPECT_TRUE(NiceTicks(NAN, 1).values.empty());
}

TEST(LineChartTest, WritesARealNonBlankPngOfTheRequestedSize) {
  TempDir dir("line_chart");
  const std::string path = (dir.path / "sine.png").string();
  WriteLineChartPng(Sine(1), path, 640, 400);
  const auto info = InspectPng(path);
  ASSERT_TRUE(info.signature_ok) << path;
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 400u);
  EXPECT_GT(info.bytes, 1000u);
  // Text, frame and the curve: more than 1% of the pixels, less than half.
  EXPECT_GT(info.non_white, 640 * 400 / 100);
  EXPECT_LT(info.non_white, 640 * 400 / 2);
  // The curve itself, in the first series' colour (tab10 blue, 31,119,180).
  EXPECT_GT(CountColour(path, 31, 119, 180), 300);
}

TEST(LineChartTest, SeveralSeriesGetALegendAndTheirOwnColours) {
  TempDir dir("line_chart_legend");
  const std::string one = (dir.path / "one.png").string(), three = (dir.path / "three.png").string();
  WriteLineChartPng(Sine(1), one);
  WriteLineChartPng(Sine(3), three);
  EXPECT_LT(CountColour(one, 255, 127, 14), 10);  // no orange without a second series
  EXPECT_GT(CountColour(three, 255, 127, 14), 300);
  EXPECT_GT(CountColour(three, 44, 160, 44), 300);
}

// A band (e.g. min to max over seeds) is filled in the series' colour,
// lightened: tab10 blue at 18 % over white is about (215, 230, 241).
TEST(LineChartTest, ASeriesBandIsFilledUnderItsLine) {
  TempDir dir("line_chart_band");
  const std::string plain = (dir.path / "plain.png").string(), banded = (dir.path / "band.png").string();
  LineChart c = Sine(1);
  WriteLineChartPng(c, plain);
  for (double y : c.series[0].y) {
    c.series[0].band_low.push_back(y - 3);
    c.series[0].band_high.push_back(y + 3);
  }
  WriteLineChartPng(c, banded);
  // The plain chart has that colour only on its line's antialiased edges.
  const int64_t plain_px = CountColour(plain, 215, 230, 241, 6), band_px = CountColour(banded, 215, 230, 241, 6);
  EXPECT_LT(plain_px, 500);
  EXPECT_GT(band_px, 10 * plain_px + 5000) << plain_px;
  EXPECT_GT(CountColour(banded, 31, 119, 180), 300) << "the line is still drawn over the band";
}

TEST(LineChartTest, EmptyAndSinglePointChartsAreStillDrawn) {
  TempDir dir("line_chart_empty");
  LineChart empty;
  empty.title = "nothing";
  empty.series.push_back({"none", {}, {}, {}, {}});
  const std::string a = (dir.path / "empty.png").string();
  WriteLineChartPng(empty, a);
  EXPECT_TRUE(InspectPng(a).signature_ok);
  EXPECT_GT(InspectPng(a).non_white, 1000);  // frame, ticks, "no data"

  LineChart single;
  single.title = "one point";
  single.series.push_back({"p", {5000}, {0.5}, {}, {}});
  single.series.push_back({"bad", {NAN, 1}, {1, INFINITY}, {}, {}});
  const std::string b = (dir.path / "single.png").string();
  WriteLineChartPng(single, b);
  EXPECT_GT(CountColour(b, 31, 119, 180), 10);  // its dot
}

TEST(LineChartTest, GridHasOneCellPerChart) {
  TempDir dir("line_chart_grid");
  const std::string path = (dir.path / "grid.png").string();
  WriteChartGridPng({Sine(1), Sine(2), Sine(1)}, 2, "a grid", path, 400, 300);
  const auto info = InspectPng(path);
  ASSERT_TRUE(info.signature_ok);
  EXPECT_EQ(info.width, 800u);
  EXPECT_EQ(info.height, 40u + 2 * 300u);
  EXPECT_GT(CountColour(path, 31, 119, 180), 900);
}

TEST(LineChartTest, BadSizeAndUnwritablePathThrow) {
  EXPECT_THROW(WriteLineChartPng(Sine(1), "/tmp/x.png", 10, 10), std::invalid_argument);
  EXPECT_THROW(WriteLineChartPng(Sine(1), "/nonexistent/dir/x.png"), std::runtime_error);
  EXPECT_THROW(WriteChartGridPng({}, 2, "t", "/tmp/x.png"), std::invalid_argument);
}

constexpr const char* kRun =
    R"({"time_ns":1000,"role":"actor","id":0,"status":{"env_steps":1000,"env_steps_per_s":200.0}}
{"time_ns":2000,"role":"learner","id":0,"status":{"updates":100,"updates_per_s":50.0,"mean_q":-1.5,"episodes":4,"episode_return":-20.0,"episode_cost":3.0,"success_rate":0.25,"collision_rate":0.5,"timeout_rate":0.25}}
{"time_ns":3000,"role":"actor","id":0,"status":{"env_steps":3000,"env_steps_per_s":210.0}}
{"time_ns":4000,"role":"learner","id":0,"status":{"updates":300,"updates_per_s":52.0,"mean_q":-0.5,"episodes":9,"episode_return":10.0,"episode_cost":2.0,"success_rate":0.5,"collision_rate":0.25,"timeout_rate":0.25}}
{"time_ns":4500,"role":"replay","id":0,"status":{"size":3000}}
{"note":"not a status"}
)";

TEST(RunPlotsTest, WritesOneChartPerReportedFieldAndAnOverview) {
  TempDir dir("run_plots");
  std::ofstream(dir.path / "metrics.jsonl") << kRun;
  const RunPlots plots = PlotRun(dir.path.string());
  std::vector<std::string> names;
  for (const std::string& p : plots.pngs) {
    names.push_back(fs::path(p).filename().string());
    EXPECT_EQ(fs::path(p).parent_path(), dir.path / "plots");
    const auto info = InspectPng(p);
    EXPECT_TRUE(info.signature_ok) << p;
    EXPECT_GT(info.non_white, 1000) << p;
  }
  // No mean_speed_mps and no out_of_bounds_rate in this run.
  EXPECT_EQ(names,
            (std::vector<std::string>{"episode_return.png", "outcome_rates.png", "episode_cost.png", "mean_q.png",
                                      "updates_per_s.png", "env_steps_per_s.png", "overview.png"}));
  EXPECT_EQ(plots.metrics.skipped, 1);
  const std::string summary = Summary(plots);
  EXPECT_NE(summary.find("6 lines (2 actor, 2 learner, 1 replay statuses), 1 skipped"), std::string::npos) << summary;
  EXPECT_NE(summary.find("first: line 6"), std::string::npos) << summary;
  // Three outcome series: success, collision, timeout in legend colours.
  const std::string outcomes = (dir.path / "plots" / "outcome_rates.png").string();
  EXPECT_GT(CountColour(outcomes, 255, 127, 14), 100);
  EXPECT_GT(CountColour(outcomes, 44, 160, 44), 40);
}

TEST(RunPlotsTest, AgentMetricsGetTheirChartsOnlyWhenReported) {
  // A dynamic_td3 run: lambda, J_c and the limit (the null is a diverged
  // metric, which the learner writes as JSON null, and is skipped).
  TempDir dir("run_plots_agent");
  std::ofstream(dir.path / "metrics.jsonl")
      << R"({"time_ns":1000,"role":"actor","id":0,"status":{"env_steps":1000,"env_steps_per_s":200.0}}
{"time_ns":2000,"role":"learner","id":0,"status":{"updates":100,"lambda":0.5,"lagrange_cost":4.0,"cost_limit":2.0,"alpha":null}}
{"time_ns":3000,"role":"actor","id":0,"status":{"env_steps":3000,"env_steps_per_s":210.0}}
{"time_ns":4000,"role":"learner","id":0,"status":{"updates":300,"lambda":1.5,"lagrange_cost":3.0,"cost_limit":2.0,"alpha":null}}
)";
  const RunPlots plots = PlotRun(dir.path.string());
  std::vector<std::string> names;
  for (const std::string& p : plots.pngs) names.push_back(fs::path(p).filename().string());
  EXPECT_NE(std::find(names.begin(), names.end(), "lambda.png"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "constraint.png"), names.end());
  EXPECT_GT(InspectPng((dir.path / "plots" / "lambda.png").string()).non_white, 1000);
  // The first run above reports none of them: no such charts there (checked
  // by the exact list of WritesOneChartPerReportedFieldAndAnOverview).
}

TEST(RunPlotsTest, BadRunDirectoriesAreMetricsErrors) {
  TempDir dir("run_plots_bad");
  EXPECT_THROW(PlotRun((dir.path / "missing").string()), MetricsError);
  EXPECT_THROW(PlotRun(dir.path.string()), MetricsError);  // no metrics.jsonl
  std::ofstream(dir.path / "metrics.jsonl") << R"({"time_ns":1,"role":"replay","id":0,"status":{"size":1}})"
                                            << "\n";
  try {
    PlotRun(dir.path.string());
    FAIL() << "no error";
  } catch (const MetricsError& e) {
    EXPECT_NE(std::string(e.what()).find("no actor or learner status"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dtd3::plot
