#include "common/config/config.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace dtd3::config {
namespace {

std::string WriteTemp(const std::string& text) {
  char name[] = "/tmp/dtd3_config_XXXXXX";
  const int fd = mkstemp(name);
  EXPECT_GE(fd, 0);
  std::FILE* f = fdopen(fd, "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return name;
}

// Returns the ConfigError message of loading `text` with `overrides`, or "".
std::string LoadError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  const std::string path = WriteTemp(text);
  std::string message;
  try {
    LoadConfig(path, overrides);
  } catch (const ConfigError& e) {
    message = e.what();
  }
  std::remove(path.c_str());
  return message;
}

TEST(ConfigTest, DefaultsAreValidAndMatchDesign) {
  const Config c = LoadConfig("", {});
  EXPECT_DOUBLE_EQ(c.env().arena_size_m(), 100.0);
  EXPECT_DOUBLE_EQ(c.env().dt_s(), 0.5);
  EXPECT_EQ(c.env().max_steps(), 500);
  EXPECT_DOUBLE_EQ(c.env().sensor().outlier_prob(), 0.03);
  EXPECT_DOUBLE_EQ(c.agent().lagrange().cost_limit(), 10.0);
  EXPECT_EQ(c.agent().batch_size(), 64);
  // The paper's agent with its sampler and the MPC teacher.
  EXPECT_EQ(c.agent().kind(), AgentConfig::DYNAMIC_TD3);
  EXPECT_EQ(c.replay().sampler(), ReplayConfig::PRIORITIZED);
  EXPECT_DOUBLE_EQ(c.actor().teacher_fraction(), 1.0);
  EXPECT_DOUBLE_EQ(c.agent().teacher_bc_weight(), 3.0);
  // The set encoder, a collision's cost-to-go, and a budget of ~13 minutes.
  EXPECT_EQ(c.agent().network(), AgentConfig::SET_ENCODER);
  EXPECT_EQ(c.agent().collision_cost_horizon(), 20);
  EXPECT_EQ(c.run().budget_updates(), 120000);
  // Perception is off until the pipeline uses it; the paper's gate and window.
  EXPECT_FALSE(c.perception().pag_kf());
  EXPECT_FALSE(c.perception().atrem());
  EXPECT_EQ(c.perception().filter().window(), 10);
  EXPECT_DOUBLE_EQ(c.perception().filter().gate_eta(), 9.21);
  EXPECT_EQ(c.perception().fusion().horizon_steps(), 4);
  EXPECT_EQ(c.perception().fusion().alpha_mode(), FusionConfig::CONFIDENCE);
  EXPECT_EQ(c.perception().predictor().history_steps(), 10);
  EXPECT_EQ(c.perception().predictor().embed_width(), 32);
  EXPECT_EQ(c.perception().predictor().lstm_hidden(), 32);
  EXPECT_EQ(c.perception().predictor().attention_heads(), 4);
}

TEST(ConfigTest, OverridesApplyInOrder) {
  const std::string path = WriteTemp("scenario: \"x\"\nenv { dynamic_obstacles: 2 }\n");
  const Config c = LoadConfig(path, {"env.dynamic_obstacles=4", "env.sensor.noise=OFF", "env.dt_s=0.25",
                                     "env.threat.intent_weights=1,0,0,0,0", "scenario=y"});
  std::remove(path.c_str());
  EXPECT_EQ(c.env().dynamic_obstacles(), 4);
  EXPECT_EQ(c.env().sensor().noise(), SensorConfig::OFF);
  EXPECT_DOUBLE_EQ(c.env().dt_s(), 0.25);
  ASSERT_EQ(c.env().threat().intent_weights_size(), 5);
  EXPECT_DOUBLE_EQ(c.env().threat().intent_weights(0), 1.0);
  EXPECT_EQ(c.scenario(), "y");
}

TEST(ConfigTest, SyntaxErrorNamesLine) {
  const std::string e = LoadError("env {\n  max_steps: 10\n  dt_s: fast\n}\n");
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
}

TEST(ConfigTest, UnknownFieldInFileIsRejected) {
  const std::string e = LoadError("env { no_such_field: 1 }\n");
  EXPECT_NE(e.find("no_such_field"), std::string::npos) << e;
}

TEST(ConfigTest, UnknownOverridePathIsRejected) {
  const std::string e = LoadError("", {"env.nope=1"});
  EXPECT_NE(e.find("env.nope"), std::string::npos) << e;
}

TEST(ConfigTest, WrongTypeIsRejected) {
  EXPECT_NE(LoadError("", {"env.dt_s=fast"}).find("env.dt_s (fast) must be a number"), std::string::npos);
  EXPECT_NE(LoadError("", {"env.max_steps=1.5"}).find("must be an integer"), std::string::npos);
  EXPECT_NE(LoadError("", {"env.sensor.noise=MAYBE"}).find("must be one of ON, OFF"), std::string::npos);
  EXPECT_NE(LoadError("", {"env=3"}).find("is a message"), std::string::npos);
}

// A discovery-server list with a UDP profile loads; a skipped server id
// (empty entry) is allowed, as in Fast DDS's ROS_DISCOVERY_SERVER.
TEST(ConfigTest, DiscoveryServerListWithUdpProfileIsValid) {
  EXPECT_EQ(LoadError("", {"transport.participant_profile=udp", "transport.discovery_server=10.1.2.3:11811"}), "");
  EXPECT_EQ(LoadError("", {"transport.participant_profile=udp",
                           "transport.discovery_server=;10.1.2.3:11811;192.168.0.1:14520"}),
            "");
  EXPECT_NE(LoadError("", {"transport.participant_profile=udp", "transport.discovery_server=;"}).find(
                "transport.discovery_server (\";\") must be IPv4:PORT"),
            std::string::npos);
  EXPECT_NE(LoadError("", {"transport.participant_profile=udp", "transport.discovery_server=10.1.2.3:+5"}).find(
                "transport.discovery_server (\"10.1.2.3:+5\") must be"),
            std::string::npos);
}

struct BadValueCase {
  std::string override_;
  std::string expected;  // substring of the message
};

class BadValueTest : public ::testing::TestWithParam<BadValueCase> {};

TEST_P(BadValueTest, RejectedWithFieldPathValueAndRule) {
  const std::string e = LoadError("", {GetParam().override_});
  EXPECT_NE(e.find(GetParam().expected), std::string::npos) << "message: " << e;
}

INSTANTIATE_TEST_SUITE_P(
    Rules, BadValueTest,
    ::testing::Values(
        BadValueCase{"env.dt_s=0", "env.dt_s (0) must be > 0"},
        BadValueCase{"env.dt_s=-1", "env.dt_s (-1) must be > 0"},
        BadValueCase{"env.uav_radius_m=-0.5", "env.uav_radius_m (-0.5) must be > 0"},
        BadValueCase{"env.threat.radius_m=-1", "env.threat.radius_m (-1) must be > 0"},
        BadValueCase{"env.dynamic_obstacles=6", "env.dynamic_obstacles (6) must be in [0, 5]"},
        BadValueCase{"env.static_obstacles=4", "env.static_obstacles (4) must be in [0, 3]"},
        BadValueCase{"env.sensor.outlier_prob=1.5", "env.sensor.outlier_prob (1.5) must be in [0, 1]"},
        BadValueCase{"env.v_max_mps=0", "env.v_max_mps (0) must be > env.v_min_mps"},
        BadValueCase{"env.static_radius_max_m=1", "env.static_radius_max_m (1) must be >="},
        BadValueCase{"env.threat.intent_weights=1,2", "env.threat.intent_weights (2) must have 5"},
        BadValueCase{"env.dt_s=nan", "env.dt_s (nan) must be > 0"},
        BadValueCase{"agent.gamma=1", "agent.gamma (1) must be in [0, 1)"},
        BadValueCase{"eval.episodes=0", "eval.episodes (0) must be > 0"},
        BadValueCase{"mpc.samples=0", "mpc.samples (0) must be > 0"},
        BadValueCase{"replay.min_size_to_sample=0", "replay.min_size_to_sample (0) must be >= 1"},
        BadValueCase{"replay.snapshot_every_s=-5", "replay.snapshot_every_s (-5) must be >= 0"},
        BadValueCase{"transport.run_namespace=a/b", "transport.run_namespace (\"a/b\")"},
        BadValueCase{"transport.discovery_server=10.0.0.1",
                     "transport.discovery_server (\"10.0.0.1\") must be IPv4:PORT entries separated by ';'"},
        BadValueCase{"transport.discovery_server=10.0.0.300:11811",
                     "transport.discovery_server (\"10.0.0.300:11811\") must be IPv4:PORT"},
        BadValueCase{"transport.discovery_server=10.0.0.1:0", "transport.discovery_server (\"10.0.0.1:0\") must be"},
        BadValueCase{"transport.discovery_server=10.0.0.1:11811",
                     "transport.discovery_server (\"10.0.0.1:11811\") needs a UDP transport: "
                     "transport.participant_profile udp or default (or a UDP profile of transport.profiles_file), not shm"},
        BadValueCase{"eval.seed=-3", "eval.seed (-3) must be >= 0"},
        BadValueCase{"perception.filter.window=1", "perception.filter.window (1) must be in [2, 64]"},
        BadValueCase{"perception.filter.jerk_psd_m2ps5=0", "perception.filter.jerk_psd_m2ps5 (0) must be > 0"},
        BadValueCase{"perception.filter.gate_eta=-1", "perception.filter.gate_eta (-1) must be > 0"},
        BadValueCase{"perception.filter.r_floor_m2=nan", "perception.filter.r_floor_m2 (nan) must be > 0"},
        BadValueCase{"perception.filter.initial_r_m2=0.001",
                     "perception.filter.initial_r_m2 (0.001) must be >= perception.filter.r_floor_m2"},
        BadValueCase{"perception.filter.initial_vel_var_m2ps2=0",
                     "perception.filter.initial_vel_var_m2ps2 (0) must be > 0"},
        BadValueCase{"perception.fusion.horizon_steps=0", "perception.fusion.horizon_steps (0) must be in [1, 32]"},
        BadValueCase{"perception.fusion.sigma_b_m=0", "perception.fusion.sigma_b_m (0) must be > 0"},
        BadValueCase{"perception.fusion.min_confidence=0", "perception.fusion.min_confidence (0) must be in (0, 1]"},
        BadValueCase{"perception.fusion.alpha_constant=1.5",
                     "perception.fusion.alpha_constant (1.5) must be in [0, 1]"},
        BadValueCase{"perception.fusion.confidence_sigma_ref_m=-2",
                     "perception.fusion.confidence_sigma_ref_m (-2) must be > 0"},
        BadValueCase{"agent.lagrange.ema_decay=1", "agent.lagrange.ema_decay (1) must be in [0, 1)"},
        BadValueCase{"agent.lagrange.window_episodes=0", "agent.lagrange.window_episodes (0) must be in [1, 100000]"},
        BadValueCase{"agent.lagrange.lambda_init=20",
                     "agent.lagrange.lambda_init (20) must be in [0, agent.lagrange.lambda_max (10)]"},
        BadValueCase{"agent.lagrange.cost_limit=-1", "agent.lagrange.cost_limit (-1) must be >= 0"},
        BadValueCase{"agent.lagrange.kd=-0.5", "agent.lagrange.kd (-0.5) must be >= 0"},
        BadValueCase{"agent.lagrange.d_delay=0", "agent.lagrange.d_delay (0) must be in [1, 100000]"},
        BadValueCase{"agent.entropy_explorer.beta0=-0.1", "agent.entropy_explorer.beta0 (-0.1) must be >= 0"},
        BadValueCase{"agent.entropy_explorer.decay=1", "agent.entropy_explorer.decay (1) must be in [0, 1)"},
        BadValueCase{"agent.entropy_explorer.k=64",
                     "agent.entropy_explorer.k (64) must be in [1, agent.batch_size (64))"},
        BadValueCase{"agent.entropy_explorer.embed_dim=0",
                     "agent.entropy_explorer.embed_dim (0) must be in [1, 4096]"},
        BadValueCase{"perception.predictor.history_steps=1",
                     "perception.predictor.history_steps (1) must be in [2, 64]"},
        BadValueCase{"perception.predictor.embed_width=0", "perception.predictor.embed_width (0) must be in [1, 1024]"},
        BadValueCase{"perception.predictor.lstm_hidden=-3",
                     "perception.predictor.lstm_hidden (-3) must be in [1, 1024]"},
        BadValueCase{"perception.predictor.attention_heads=5",
                     "perception.predictor.attention_heads (5) must be >= 1 and divide 2 * "
                     "perception.predictor.lstm_hidden (64)"},
        BadValueCase{"perception.predictor.attention_heads=0",
                     "perception.predictor.attention_heads (0) must be >= 1"},
        BadValueCase{"perception.predictor.learning_rate=0", "perception.predictor.learning_rate (0) must be > 0"},
        BadValueCase{"perception.predictor.batch_size=0", "perception.predictor.batch_size (0) must be >= 1"},
        BadValueCase{"transport.security_dir=/nonexistent/pki",
                     "transport.security_dir (\"/nonexistent/pki\") must be a directory written by "
                     "deploy/security/make_pki.sh"},
        BadValueCase{"perception.online.sample_fraction=0", "perception.online.sample_fraction (0) must be in (0, 1]"},
        BadValueCase{"perception.online.batch_samples=0", "perception.online.batch_samples (0) must be in [1, 4096]"},
        BadValueCase{"perception.online.min_samples=200000",
                     "perception.online.min_samples (200000) must be in [1, perception.online.buffer_samples (100000)]"},
        BadValueCase{"perception.online.train_every_updates=0",
                     "perception.online.train_every_updates (0) must be >= 1"},
        BadValueCase{"actor.teacher_fraction=1.5", "actor.teacher_fraction (1.5) must be in [0, 1]"},
        BadValueCase{"agent.teacher_bc_weight=-1", "agent.teacher_bc_weight (-1) must be >= 0"},
        BadValueCase{"agent.cost_scale=0", "agent.cost_scale (0) must be > 0"}));

// ITD3 and DYNAMIC_TD3 bring their prioritized sampler unless one is set;
// an explicit UNIFORM for them is refused by name.
TEST(ConfigTest, Itd3AndDynamicTd3BringTheirSamplerUnlessOneIsSet) {
  for (const char* kind : {"agent.kind=ITD3", "agent.kind=DYNAMIC_TD3"}) {
    EXPECT_EQ(LoadError("", {kind}), "") << kind;
    EXPECT_NE(LoadError("", {kind, "replay.sampler=UNIFORM"}).find("replay.sampler (UNIFORM) must be PRIORITIZED"),
              std::string::npos)
        << kind;
  }
  EXPECT_EQ(LoadError("", {"agent.kind=TD3"}), "");
}

// An unset agent.network follows the observation: the set encoder where it
// can read the state, the MLP elsewhere; an explicit choice stays.
TEST(ConfigTest, TheNetworkDefaultsToTheSetEncoderOnTheEgocentricObservation) {
  EXPECT_EQ(LoadConfig("", {}).agent().network(), AgentConfig::SET_ENCODER);
  EXPECT_EQ(LoadConfig("", {"perception.pag_kf=true"}).agent().network(), AgentConfig::SET_ENCODER);
  EXPECT_EQ(LoadConfig("", {"agent.network=MLP"}).agent().network(), AgentConfig::MLP);
  for (const char* layout : {"env.observation=PAPER", "env.observation=WITH_HEADING_AND_RADII"}) {
    EXPECT_EQ(LoadConfig("", {layout}).agent().network(), AgentConfig::MLP) << layout;
  }
}

TEST(ConfigTest, SetEncoderNeedsTheEgocentricObservation) {
  EXPECT_EQ(LoadError("", {"agent.network=SET_ENCODER"}), "");  // EGOCENTRIC is the default
  EXPECT_EQ(LoadError("", {"agent.network=SET_ENCODER", "perception.pag_kf=true"}), "");
  for (const char* layout : {"PAPER", "WITH_HEADING_AND_RADII"}) {
    const std::string e = LoadError("", {"agent.network=SET_ENCODER", std::string("env.observation=") + layout});
    EXPECT_NE(e.find(std::string("env.observation (") + layout +
                     ") must be EGOCENTRIC for agent.network SET_ENCODER (the encoder reads the body-frame slot fields)"),
              std::string::npos)
        << "message: " << e;
    EXPECT_EQ(LoadError("", {std::string("env.observation=") + layout}), "");  // MLP takes any layout
  }
}

TEST(ConfigTest, AtremNeedsAModelOrOnlineTraining) {
  EXPECT_EQ(LoadError("", {"perception.pag_kf=true", "perception.atrem=true"}), "");  // trained online
  EXPECT_NE(LoadError("", {"perception.atrem=true", "perception.online.train=false"})
                .find("perception.atrem (true) needs perception.atrem_init (a model directory written by `dtd3 "
                      "pretrain-atrem`) or perception.online.train"),
            std::string::npos);
}

TEST(ConfigTest, PresetsLoadAndDifferInObstacleCounts) {
  const std::string root = DTD3_SOURCE_DIR;
  const std::pair<const char*, std::pair<int, int>> presets[] = {
      {"s1d1", {1, 1}}, {"s3d2", {3, 2}}, {"s3d3", {3, 3}}, {"s3d4", {3, 4}}, {"s3d5", {3, 5}}};
  for (const auto& [name, counts] : presets) {
    const Config c = LoadConfig(root + "/deploy/configs/" + name + ".textproto", {});
    EXPECT_EQ(c.scenario(), name);
    EXPECT_EQ(c.env().static_obstacles(), counts.first) << name;
    EXPECT_EQ(c.env().dynamic_obstacles(), counts.second) << name;
  }
}

}  // namespace
}  // namespace dtd3::config
