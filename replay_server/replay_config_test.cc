#include "replay_server/replay_config.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace dtd3::replay {
namespace {

TEST(ReplayConfigTest, DefaultsAreValid) { EXPECT_TRUE(ValidateReplayConfig(ReplayConfig()).ok()); }

TEST(ReplayConfigTest, EveryRuleNamesTheFieldAndValue) {
  struct Case {
    std::function<void(ReplayConfig*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](ReplayConfig* c) { c->set_capacity(0); }, "replay.capacity (0) must be in [1, 2^31 - 1]"},
      {[](ReplayConfig* c) { c->set_alpha(-0.5); }, "replay.alpha (-0.5) must be >= 0"},
      {[](ReplayConfig* c) { c->set_beta_start(1.5); }, "replay.beta_start (1.5) must be in [0, 1]"},
      {[](ReplayConfig* c) { c->set_beta_end(-1); }, "replay.beta_end (-1) must be in [0, 1]"},
      {[](ReplayConfig* c) { c->set_beta_anneal_samples(-1); }, "replay.beta_anneal_samples (-1) must be >= 0"},
      {[](ReplayConfig* c) { c->set_priority_eps(-1e-3); }, "replay.priority_eps (-0.001) must be > 0"},
      {[](ReplayConfig* c) { c->set_priority_eps(0); }, "replay.priority_eps (0) must be > 0"},
      {[](ReplayConfig* c) { c->set_min_size_to_sample(2000000); },
       "replay.min_size_to_sample (2000000) must be <= replay.capacity (1000000)"},
      {[](ReplayConfig* c) { c->set_min_size_to_sample(0); },
       "replay.min_size_to_sample (0) must be >= 1"},
      {[](ReplayConfig* c) { c->set_samples_per_insert(-2); },
       "replay.samples_per_insert (-2) must be >= 0"},
      {[](ReplayConfig* c) {
         c->set_samples_per_insert(8);
         c->set_samples_per_insert_error_buffer(2);
       },
       "replay.samples_per_insert_error_buffer (2) must be >= (replay.samples_per_insert + 1) / 2 = 4.5, or one "
       "insert or sample could never proceed"},
      {[](ReplayConfig* c) { c->set_snapshot_every_s(-1); },
       "replay.snapshot_every_s (-1) must be >= 0"},
  };
  for (const Case& c : cases) {
    ReplayConfig config;
    c.edit(&config);
    const Status st = ValidateReplayConfig(config);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << c.message;
    EXPECT_EQ(st.message(), c.message);
  }
}

}  // namespace
}  // namespace dtd3::replay
