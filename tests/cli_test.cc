// The dtd3 command line as a user meets it: bad input exits with status 2
// and names the field, the value and the rule; --help works everywhere;
// eval writes a valid report and pictures.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

std::string Preset(const std::string& name) { return SourceDir() + "/deploy/configs/" + name + ".textproto"; }

struct BadInputCase {
  std::string args;
  std::string expected;  // substring of the message
};

class BadInputTest : public ::testing::TestWithParam<BadInputCase> {};

TEST_P(BadInputTest, ExitsWithStatusTwoAndNamesTheField) {
  const Result r = RunDtd3(GetParam().args);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(GetParam().expected), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    Cli, BadInputTest,
    ::testing::Values(BadInputCase{"eval --set env.dt_s=0", "env.dt_s (0) must be > 0"},
                      BadInputCase{"eval --set env.threat.radius_m=-2", "env.threat.radius_m (-2) must be > 0"},
                      BadInputCase{"eval --set env.dynamic_obstacles=9", "env.dynamic_obstacles (9) must be in [0, 5]"},
                      BadInputCase{"eval --set env.no_such=1", "unknown field 'env.no_such'"},
                      BadInputCase{"eval --set env.max_steps=many", "env.max_steps (many) must be an integer"},
                      BadInputCase{"eval --config /nonexistent.textproto", "/nonexistent.textproto"},
                      BadInputCase{"eval --policy magic", "--policy (magic) must be one of"},
                      BadInputCase{"eval --checkpoint /nonexistent", "--checkpoint /nonexistent"},
                      BadInputCase{"actor --set actor.num_envs=0", "actor.num_envs (0) must be in [1, 4096]"},
                      BadInputCase{"learner --set agent.gamma=1.5", "agent.gamma (1.5) must be in [0, 1)"},
                      BadInputCase{"replay --set replay.alpha=-1", "replay.alpha (-1) must be >= 0"},
                      BadInputCase{"launch --actors 0", "--actors (0) must be in [1, 256]"},
                      BadInputCase{"launch --max-restarts -1", "--max-restarts (-1) must be >= 0"},
                      BadInputCase{"launch --restart-delay-s 2 --restart-max-delay-s 1",
                                   "--restart-max-delay-s (1) must be finite and >= --restart-delay-s (2)"},
                      BadInputCase{"replay --set transport.participant_profile=carrier-pigeon",
                                   "transport.participant_profile (carrier-pigeon)"},
                      BadInputCase{"pretrain-atrem --out /tmp/x --steps 0", "--steps (0) must be >= 1"},
                      BadInputCase{"eval --set perception.atrem=true --set perception.online.train=false",
                                   "perception.atrem (true) needs perception.atrem_init"},
                      BadInputCase{"bench transport --secure", "bench transport --secure needs transport.security_dir"},
                      BadInputCase{"replay --set transport.security_dir=/nonexistent",
                                   "transport.security_dir (\"/nonexistent\") must be a directory written by "
                                   "deploy/security/make_pki.sh"},
                      BadInputCase{"actor --set transport.weights_key_file=/nonexistent/weights.key "
                                   "--set transport.domain_id=197",
                                   "transport.weights_key_file (\"/nonexistent/weights.key\") cannot be read"},
                      BadInputCase{"learner --set transport.weights_key_file=/nonexistent/weights.key "
                                   "--set transport.domain_id=197",
                                   "transport.weights_key_file (\"/nonexistent/weights.key\") cannot be read"},
                      BadInputCase{"no-such-command", "no-such-command"}));

TEST(CliTest, BadConfigFileNamesTheLine) {
  const std::string path = std::filesystem::temp_directory_path() / "dtd3_cli_bad.textproto";
  std::ofstream(path) << "env {\n  dt_s: 0.5\n  arena_size_m: wide\n}\n";
  const Result r = RunDtd3("eval --config " + path);
  std::filesystem::remove(path);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("line 3"), std::string::npos) << r.output;
}

// A replay snapshot that cannot be restored stops the server with status 2
// and says why (docs/REPLAY_SNAPSHOT.md), instead of a silently empty table.
TEST(CliTest, ReplayRefusesACorruptSnapshotWithStatusTwo) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("dtd3_cli_snapshot_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "replay_snapshot");
  std::ofstream(dir / "replay_snapshot" / "replay.snapshot") << "not a snapshot at all";
  const Result r = RunDtd3("replay --run-dir " + dir.string() + " --set transport.domain_id=198" +
                           " --set transport.run_namespace=cli_snapshot_" + std::to_string(getpid()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("refusing to start"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a replay snapshot"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--ignore-bad-snapshot"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "replay_snapshot" / "replay.snapshot")) << "the file must stay";
  std::filesystem::remove_all(dir);
}

TEST(CliTest, HelpOnEverySubcommand) {
  for (const char* sub : {"", "launch", "actor", "replay", "learner", "monitor", "eval", "bench", "bench env",
                          "pretrain-atrem", "plot"}) {
    const Result r = RunDtd3(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub << ": " << r.output;
    EXPECT_NE(r.output.find("--help"), std::string::npos) << sub;
  }
}

// A tiny pre-training run writes a model directory and its report (what
// loads it, and refuses another shape, is atrem_track_predictor_test.cc).
TEST(CliTest, PretrainAtremWritesAModelWithAReport) {
  const std::string dir = (std::filesystem::temp_directory_path() / "dtd3_cli_atrem_model").string();
  std::filesystem::remove_all(dir);
  const Result r = RunDtd3("pretrain-atrem --config " + Preset("s3d2") + " --out " + dir +
                           " --episodes 2 --holdout-episodes 1 --steps 5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\"rmse_m\":{\"atrem\":"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/atrem_manifest.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/atrem.bin"));
  std::filesystem::remove_all(dir);
}

TEST(CliTest, MonitorOfAnEmptyRunSaysSoAndStops) {
  const Result r = RunDtd3("monitor --set transport.domain_id=199 --set transport.run_namespace=nobody_here_" +
                           std::to_string(getpid()) + " --period 0.3 --duration 1");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no process of this run seen yet"), std::string::npos) << r.output;
}

TEST(CliTest, EvalWritesAReportAndPicturesForEveryPreset) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("dtd3_cli_eval_" + std::to_string(getpid()));
  for (const char* preset : {"s1d1", "s3d2", "s3d3", "s3d4", "s3d5"}) {
    const std::string report = (dir / (std::string(preset) + ".json")).string();
    const std::string pictures = (dir / preset).string();
    std::filesystem::create_directories(dir);
    const Result r = RunDtd3("eval --config " + Preset(preset) + " --policy apf --episodes 20 --seed 1 --report " +
                             report + " --render " + pictures + " --render-episodes 3");
    ASSERT_EQ(r.status, 0) << r.output;
    std::stringstream text;
    text << std::ifstream(report).rdbuf();
    for (const char* key : {"success_rate", "collision_rate", "out_of_bounds_rate", "timeout_rate", "flight_time_s",
                            "trajectory_m", "energy", "mean_cost", "episodes"}) {
      EXPECT_NE(text.str().find(std::string("\"") + key + "\""), std::string::npos) << preset << " " << key;
    }
    const double rates = util::JsonNumber(text.str(), "success_rate") + util::JsonNumber(text.str(), "collision_rate") +
                         util::JsonNumber(text.str(), "out_of_bounds_rate") +
                         util::JsonNumber(text.str(), "timeout_rate");
    EXPECT_NEAR(rates, 1.0, 1e-9) << preset;
    EXPECT_EQ(util::JsonNumber(text.str(), "episodes"), 20) << preset;
    int pngs = 0;
    for (const auto& f : std::filesystem::directory_iterator(pictures)) {
      std::ifstream png(f.path(), std::ios::binary);
      char magic[4] = {};
      png.read(magic, 4);
      EXPECT_EQ(std::string(magic + 1, 3), "PNG") << f.path();
      ++pngs;
    }
    EXPECT_EQ(pngs, 3) << preset;
    EXPECT_NE(r.output.find("| " + std::string(preset) + " | apf | 20 |"), std::string::npos) << r.output;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dtd3::testing
