#include "actor/weights_bundle.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/nn/policy.h"

namespace dtd3::actor {
namespace {

wire::WeightsPart Part(const std::string& name, uint64_t hash, size_t floats) {
  wire::WeightsPart p;
  p.name(name);
  p.layout_hash(hash);
  p.params(std::vector<float>(floats, 0.5f));
  return p;
}

BundleExpectation PolicyOnly() {
  BundleExpectation e;
  e.policy_layout_hash = 11;
  e.policy_floats = 4;
  return e;
}

BundleExpectation WithOnlineAtrem() {
  BundleExpectation e = PolicyOnly();
  e.atrem_layout_hash = 22;
  e.atrem_floats = 3;
  e.atrem_online = true;
  return e;
}

TEST(WeightsBundleTest, APolicyOnlyBundleIsAppliedByAnActorWithoutAtrem) {
  wire::Weights w;
  w.parts({Part("policy", 11, 4)});
  BundleParts parts;
  EXPECT_TRUE(CheckWeightsBundle(w, PolicyOnly(), &parts).ok());
  EXPECT_EQ(parts.policy, &w.parts()[0]);
  EXPECT_EQ(parts.atrem, nullptr);
}

// What the actor service expects from its PolicyNetwork (agent.network):
// weights of the other network are refused by the layout hash.
TEST(WeightsBundleTest, AnEncoderActorRefusesMlpWeightsAndAnMlpActorEncoderWeights) {
  const nn::PolicyNetwork enc(72, 2, 32, 0, nn::PolicyHead::kDeterministic, nn::NetworkKind::kSetEncoder);
  const nn::PolicyNetwork mlp(72, 2, 32);
  for (const auto& [actor, learner] : {std::pair{&enc, &mlp}, std::pair{&mlp, &enc}}) {
    BundleExpectation e;
    e.policy_layout_hash = actor->LayoutHash();
    e.policy_floats = actor->num_parameters();
    wire::Weights w;
    w.parts({Part("policy", learner->LayoutHash(), learner->num_parameters())});
    BundleParts parts;
    EXPECT_EQ(CheckWeightsBundle(w, e, &parts).message(), "policy part: layout hash " +
                                                              std::to_string(learner->LayoutHash()) +
                                                              " != " + std::to_string(actor->LayoutHash()));
    w.parts({Part("policy", actor->LayoutHash(), actor->num_parameters())});
    EXPECT_TRUE(CheckWeightsBundle(w, e, &parts).ok());
  }
}

TEST(WeightsBundleTest, BothPartsAreFoundInAnyOrder) {
  wire::Weights w;
  w.parts({Part("atrem", 22, 3), Part("policy", 11, 4)});
  BundleParts parts;
  EXPECT_TRUE(CheckWeightsBundle(w, WithOnlineAtrem(), &parts).ok());
  EXPECT_EQ(parts.policy, &w.parts()[1]);
  EXPECT_EQ(parts.atrem, &w.parts()[0]);
}

TEST(WeightsBundleTest, AFixedAtremActorAcceptsABundleWithOrWithoutTheAtremPart) {
  BundleExpectation fixed = WithOnlineAtrem();
  fixed.atrem_online = false;
  wire::Weights policy_only;
  policy_only.parts({Part("policy", 11, 4)});
  BundleParts parts;
  EXPECT_TRUE(CheckWeightsBundle(policy_only, fixed, &parts).ok());
  EXPECT_EQ(parts.atrem, nullptr);
  wire::Weights both;
  both.parts({Part("policy", 11, 4), Part("atrem", 22, 3)});
  EXPECT_TRUE(CheckWeightsBundle(both, fixed, &parts).ok());
  EXPECT_NE(parts.atrem, nullptr);
}

// Any bad part refuses the whole bundle: a policy never runs with a
// predictor of another bundle version.
TEST(WeightsBundleTest, EveryDefectIsRefusedByReason) {
  struct Case {
    std::vector<wire::WeightsPart> parts;
    BundleExpectation expected;
    std::string reason;
  };
  auto nan_atrem = Part("atrem", 22, 3);
  nan_atrem.params()[1] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Case> cases = {
      {{}, PolicyOnly(), "no policy part"},
      {{Part("policy", 12, 4)}, PolicyOnly(), "policy part: layout hash 12 != 11"},
      {{Part("policy", 11, 5)}, PolicyOnly(), "policy part: 5 parameters != 4"},
      {{Part("policy", 11, 4), Part("policy", 11, 4)}, PolicyOnly(), "two policy parts"},
      {{Part("policy", 11, 4), Part("atrem", 22, 3)}, PolicyOnly(), "an atrem part, but this actor runs no ATREM"},
      {{Part("policy", 11, 4), Part("critic", 1, 1)}, PolicyOnly(), "unknown part 'critic'"},
      {{Part("policy", 11, 4)}, WithOnlineAtrem(), "no atrem part (the learner trains ATREM online)"},
      {{Part("policy", 11, 4), Part("atrem", 23, 3)}, WithOnlineAtrem(), "atrem part: layout hash 23 != 22"},
      {{Part("policy", 11, 4), Part("atrem", 22, 2)}, WithOnlineAtrem(), "atrem part: 2 parameters != 3"},
      {{Part("policy", 11, 4), nan_atrem}, WithOnlineAtrem(), "atrem part: non-finite parameter"},
      {{Part("policy", 11, 4), Part("atrem", 22, 3), Part("atrem", 22, 3)}, WithOnlineAtrem(), "two atrem parts"},
  };
  for (const Case& c : cases) {
    wire::Weights w;
    w.parts(c.parts);
    BundleParts parts;
    const util::Status status = CheckWeightsBundle(w, c.expected, &parts);
    EXPECT_EQ(status.code(), util::StatusCode::kInvalidArgument) << c.reason;
    EXPECT_EQ(status.message(), c.reason);
  }
}

}  // namespace
}  // namespace dtd3::actor
