// `dtd3 bench learner` as a user runs it, on tiny sizes (a few seconds):
// every line is a well-formed flat JSON object with the expected keys, the
// PyTorch reference runs in the same command when python3 has torch (and a
// paired ratio follows), a missing reference script means a "not_run" line
// and no ratio, and bad flags exit 2 naming the flag, the value and the rule.
#include <gtest/gtest.h>

#include <cctype>
#include <ostream>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

// A tiny one-kind, one-size, one-repetition run.
constexpr char kQuick[] =
    "bench learner --obs 8 --batch 16 --updates 5 --warmup 1 --repetitions 1 --seconds 0.05";

// Validates one flat JSON object: string keys; string, number, true,
// false or null values. Fills *keys.
bool FlatJsonObject(const std::string& s, std::vector<std::string>* keys) {
  size_t i = 0;
  auto ws = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  auto string = [&](std::string* out) {
    if (i >= s.size() || s[i] != '"') return false;
    for (++i; i < s.size() && s[i] != '"'; ++i) {
      if (static_cast<unsigned char>(s[i]) < 0x20) return false;
      if (s[i] == '\\') ++i;
      if (out) *out += s[i];
    }
    if (i >= s.size()) return false;
    ++i;
    return true;
  };
  auto literal = [&](const char* word) {
    const std::string w = word;
    if (s.compare(i, w.size(), w) != 0) return false;
    i += w.size();
    return true;
  };
  auto value = [&] {
    if (i >= s.size()) return false;
    if (s[i] == '"') return string(nullptr);
    if (literal("true") || literal("false") || literal("null")) return true;
    char* end = nullptr;
    std::strtod(s.c_str() + i, &end);
    if (end == s.c_str() + i) return false;
    i = static_cast<size_t>(end - s.c_str());
    return true;
  };
  ws();
  if (i >= s.size() || s[i++] != '{') return false;
  for (;;) {
    ws();
    std::string key;
    if (!string(&key)) return false;
    keys->push_back(key);
    ws();
    if (i >= s.size() || s[i++] != ':') return false;
    ws();
    if (!value()) return false;
    ws();
    if (i < s.size() && s[i] == ',') {
      ++i;
      continue;
    }
    if (i < s.size() && s[i] == '}') {
      ++i;
      break;
    }
    return false;
  }
  ws();
  return i == s.size();
}

struct Line {
  std::string text;
  std::vector<std::string> keys;
  bool Has(const std::string& key) const {
    for (const auto& k : keys) {
      if (k == key) return true;
    }
    return false;
  }
  bool Is(const std::string& metric) const { return text.find("\"metric\": \"" + metric + "\"") != std::string::npos; }
};

// Every output line must be a JSON object of the learner bench.
std::vector<Line> ParseLines(const std::string& output) {
  std::vector<Line> lines;
  std::istringstream in(output);
  std::string text;
  while (std::getline(in, text)) {
    if (text.empty()) continue;
    Line line{text, {}};
    EXPECT_TRUE(FlatJsonObject(text, &line.keys)) << "not a flat JSON object: " << text;
    for (const char* key : {"bench", "metric", "value", "unit"}) EXPECT_TRUE(line.Has(key)) << key << " in " << text;
    EXPECT_NE(text.find("\"bench\": \"learner\""), std::string::npos) << text;
    lines.push_back(line);
  }
  return lines;
}

int Count(const std::vector<Line>& lines, const std::string& metric) {
  int n = 0;
  for (const auto& l : lines) n += l.Is(metric) ? 1 : 0;
  return n;
}

const Line* Find(const std::vector<Line>& lines, const std::string& metric) {
  for (const auto& l : lines) {
    if (l.Is(metric)) return &l;
  }
  return nullptr;
}

bool PythonHasTorch() { return std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") == 0; }

TEST(LearnerBenchCliTest, PrintsJsonLinesAndRunsTheReferenceInTheSameCommand) {
  const Result r = RunDtd3(std::string(kQuick) + " --kinds td3");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<Line> lines = ParseLines(r.output);
  ASSERT_EQ(Count(lines, "updates_per_s"), 1) << r.output;
  const Line& td3 = *Find(lines, "updates_per_s");
  for (const char* key : {"agent", "obs", "batch", "threads", "rep", "updates", "is_weights", "mflop_per_update",
                          "gflops", "sgemm_fraction", "flop_basis"}) {
    EXPECT_TRUE(td3.Has(key)) << key << " in " << td3.text;
  }
  EXPECT_GT(util::JsonNumber(td3.text, "value"), 0) << td3.text;
  EXPECT_EQ(Count(lines, "sgemm_gflops"), 1) << r.output;
  EXPECT_EQ(Count(lines, "updates_per_s_summary"), 1) << r.output;
  EXPECT_EQ(Count(lines, "sgemm_fraction_summary"), 1) << r.output;
  EXPECT_EQ(Count(lines, "policy_forwards_per_s"), 2) << r.output;  // batch 16 and 64
  if (PythonHasTorch()) {
    const Line* ref = Find(lines, "reference_updates_per_s");
    ASSERT_NE(ref, nullptr) << r.output;
    EXPECT_GT(util::JsonNumber(ref->text, "value"), 0) << ref->text;
    const Line* ratio = Find(lines, "td3_vs_reference");
    ASSERT_NE(ratio, nullptr) << r.output;
    for (const char* key : {"min", "max", "reps", "obs", "batch"}) EXPECT_TRUE(ratio->Has(key)) << key;
  } else {
    EXPECT_NE(r.output.find("\"status\": \"not_run\""), std::string::npos) << r.output;
    EXPECT_EQ(Count(lines, "td3_vs_reference"), 0) << r.output;
  }
}

TEST(LearnerBenchCliTest, MissingReferenceScriptMeansNoReferenceAndNoRatio) {
  const Result r =
      RunDtd3(std::string(kQuick) + " --kinds td3,dynamic_td3 --reference-script /nonexistent/reference.py");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<Line> lines = ParseLines(r.output);
  const Line* ref = Find(lines, "reference_updates_per_s");
  ASSERT_NE(ref, nullptr) << r.output;
  EXPECT_NE(ref->text.find("\"status\": \"not_run\""), std::string::npos) << ref->text;
  EXPECT_NE(ref->text.find("/nonexistent/reference.py not found"), std::string::npos) << ref->text;
  EXPECT_NE(ref->text.find("\"value\": null"), std::string::npos) << ref->text;
  EXPECT_EQ(Count(lines, "td3_vs_reference"), 0) << r.output;
  // The ratio that needs no reference is still there.
  EXPECT_EQ(Count(lines, "dynamic_td3_cost_vs_td3"), 1) << r.output;
}

TEST(LearnerBenchCliTest, EveryKindIsTimedAndTheSetEncoderOnlyAtItsSizes) {
  const Result r = RunDtd3(std::string(kQuick) + " --kinds td3_ee,itd3,td3_set_encoder");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<Line> lines = ParseLines(r.output);
  int timed = 0, skipped = 0;
  for (const Line& line : lines) {
    if (!line.Is("updates_per_s")) continue;
    if (line.text.find("\"status\": \"skipped\"") != std::string::npos) {
      EXPECT_NE(line.text.find("td3_set_encoder"), std::string::npos) << line.text;
      ++skipped;
    } else {
      EXPECT_GT(util::JsonNumber(line.text, "value"), 0) << line.text;
      ++timed;
    }
  }
  EXPECT_EQ(timed, 2) << r.output;
  EXPECT_EQ(skipped, 1) << "kQuick's observation size is not one the set encoder takes: " << r.output;
}

// Batches labelled by the teacher (a launched run of the defaults) time the
// update with its teacher term; the reference and the FLOP count have none,
// so they are not reported, and the line says what the batch held.
TEST(LearnerBenchCliTest, ATeacherLabelledBatchHasNoReferenceAndNoFlopFraction) {
  const Result r = RunDtd3(std::string(kQuick) + " --kinds td3,dynamic_td3 --teacher-fraction 1");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<Line> lines = ParseLines(r.output);
  const Line* ref = Find(lines, "reference_updates_per_s");
  ASSERT_NE(ref, nullptr) << r.output;
  EXPECT_NE(ref->text.find("--teacher-fraction 0"), std::string::npos) << ref->text;
  EXPECT_EQ(Count(lines, "td3_vs_reference"), 0) << r.output;
  EXPECT_EQ(Count(lines, "sgemm_fraction_summary"), 0) << r.output;
  ASSERT_EQ(Count(lines, "updates_per_s"), 2) << r.output;
  for (const Line& l : lines) {
    if (!l.Is("updates_per_s")) continue;
    EXPECT_EQ(util::JsonNumber(l.text, "teacher_fraction"), 1.0) << l.text;
    EXPECT_GT(util::JsonNumber(l.text, "value"), 0) << l.text;
    EXPECT_FALSE(l.Has("sgemm_fraction")) << l.text;
  }
}

TEST(LearnerBenchCliTest, HelpNamesTheReferenceScriptOption) {
  const Result r = RunDtd3("bench learner --help");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--reference-script"), std::string::npos) << r.output;
}

struct BadFlag {
  std::string args;
  std::string expected;
};
void PrintTo(const BadFlag& f, std::ostream* os) { *os << f.args; }  // readable test names

class LearnerBenchBadFlagTest : public ::testing::TestWithParam<BadFlag> {};

TEST_P(LearnerBenchBadFlagTest, ExitsWithStatusTwoAndNamesTheFlag) {
  const Result r = RunDtd3("bench learner " + GetParam().args);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(GetParam().expected), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    LearnerBenchCli, LearnerBenchBadFlagTest,
    ::testing::Values(BadFlag{"--obs 0", "--obs (0) must be in [1, 4096]"},
                      BadFlag{"--batch 64,x", "--batch (64,x) must be a comma-separated list of integers"},
                      BadFlag{"--kinds td3,magic", "--kinds (magic) must be among td3, itd3, dynamic_td3"},
                      BadFlag{"--threads 0", "--threads (0) must be in [1, 64]"},
                      BadFlag{"--updates 0", "--updates (0) must be >= 1"},
                      BadFlag{"--repetitions 0", "--repetitions (0) must be >= 1"},
                      BadFlag{"--seconds -1", "--seconds (-1) must be > 0"},
                      BadFlag{"--teacher-fraction 2", "--teacher-fraction"},
                      BadFlag{"--no-such-flag", "--no-such-flag"}));

}  // namespace
}  // namespace dtd3::testing
