#include "common/dds/wire_checks.h"

#include <fastcdr/exceptions/Exception.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "common/dds/checked_type.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::dds {
namespace {

wire::TransitionBatch GoodBatch(const TransitionLayout& layout, uint32_t count) {
  wire::TransitionBatch m;
  m.layout_hash(layout.Hash());
  m.actor_id(3);
  m.obs_dim(static_cast<uint16_t>(layout.obs_dim));
  m.act_dim(static_cast<uint16_t>(layout.act_dim));
  m.count(count);
  m.data().assign(static_cast<size_t>(count) * layout.floats_per_item(), 0.0f);
  m.flags().assign(static_cast<size_t>(count) * TransitionLayout::kFlagsPerItem, 0);
  return m;
}

TEST(WireChecksTest, TransitionBatchShape) {
  const TransitionLayout layout{4, 2, 1, 0.99};
  EXPECT_TRUE(CheckTransitionBatchShape(GoodBatch(layout, 5), layout, 100).ok());

  wire::TransitionBatch m = GoodBatch(layout, 5);
  m.layout_hash(m.layout_hash() + 1);
  EXPECT_EQ(CheckTransitionBatchShape(m, layout, 100).verdict, BatchShape::kLayoutHash);

  m = GoodBatch(layout, 5);
  m.obs_dim(5);
  const BatchShapeCheck dims = CheckTransitionBatchShape(m, layout, 100);
  EXPECT_EQ(dims.verdict, BatchShape::kDimensions);
  EXPECT_EQ(dims.detail, "actor 3 dims (5, 2) != (4, 2)");

  m = GoodBatch(layout, 5);
  m.data().pop_back();
  EXPECT_EQ(CheckTransitionBatchShape(m, layout, 100).verdict, BatchShape::kSize);
  m = GoodBatch(layout, 5);
  m.flags().push_back(0);
  EXPECT_EQ(CheckTransitionBatchShape(m, layout, 100).verdict, BatchShape::kSize);
  m = GoodBatch(layout, 5);
  m.count(6);  // arrays sized for 5
  EXPECT_EQ(CheckTransitionBatchShape(m, layout, 100).verdict, BatchShape::kSize);
  EXPECT_EQ(CheckTransitionBatchShape(GoodBatch(layout, 0), layout, 100).verdict, BatchShape::kSize);
  EXPECT_EQ(CheckTransitionBatchShape(GoodBatch(layout, 101), layout, 100).verdict, BatchShape::kSize);
  EXPECT_TRUE(CheckTransitionBatchShape(GoodBatch(layout, 100), layout, 100).ok());
}

TEST(WireChecksTest, SampleRequestAndPriorityUpdate) {
  wire::SampleRequest r;
  r.layout_hash(7);
  EXPECT_TRUE(SampleRequestLayoutOk(r, 7));
  EXPECT_FALSE(SampleRequestLayoutOk(r, 8));
  EXPECT_FALSE(SampleBatchSizeOk(0));
  EXPECT_TRUE(SampleBatchSizeOk(1));
  EXPECT_TRUE(SampleBatchSizeOk(kMaxSampleBatch));
  EXPECT_FALSE(SampleBatchSizeOk(kMaxSampleBatch + 1));

  wire::PriorityUpdate u;
  u.layout_hash(7);
  u.keys({1, 2});
  u.td_errors({0.5f, 0.25f});
  EXPECT_TRUE(PriorityUpdateShapeOk(u, 7));
  EXPECT_FALSE(PriorityUpdateShapeOk(u, 8));
  u.td_errors().pop_back();
  EXPECT_FALSE(PriorityUpdateShapeOk(u, 7));
}

TEST(WireChecksTest, EpisodeReportAndInsertCredit) {
  wire::EpisodeReport e;
  e.layout_hash(kEpisodeReportVersion);
  e.episode_cost(1.5);
  e.episode_return(-3.0);
  EXPECT_TRUE(EpisodeReportOk(e));
  e.episode_cost(0.0);
  EXPECT_TRUE(EpisodeReportOk(e));
  e.episode_cost(-0.1);
  EXPECT_FALSE(EpisodeReportOk(e));
  e.episode_cost(std::numeric_limits<double>::infinity());
  EXPECT_FALSE(EpisodeReportOk(e));
  e.episode_cost(1.0);
  e.episode_return(std::nan(""));
  EXPECT_FALSE(EpisodeReportOk(e));
  // Found by fuzz_episode_report (docs/FUZZING.md): a finite but huge cost
  // overflowed the Lagrange multiplier's window sum and EMAs to inf.
  e.episode_return(1.0);
  e.episode_cost(kMaxEpisodeMagnitude);
  EXPECT_TRUE(EpisodeReportOk(e));
  e.episode_cost(1e300);
  EXPECT_FALSE(EpisodeReportOk(e));
  e.episode_cost(1.0);
  e.episode_return(-1e300);
  EXPECT_FALSE(EpisodeReportOk(e));
  e.episode_return(1.0);
  e.layout_hash(kEpisodeReportVersion + 1);
  EXPECT_FALSE(EpisodeReportOk(e));

  wire::InsertCredit c;
  c.layout_hash(kInsertCreditVersion);
  EXPECT_TRUE(InsertCreditOk(c));
  c.layout_hash(0);
  EXPECT_FALSE(InsertCreditOk(c));
}

TEST(WireChecksTest, Status) {
  wire::Status s;
  s.role("actor");
  s.json("{\"env_steps\":3}");
  EXPECT_TRUE(StatusIsOurs(s));
  s.json("{}");
  EXPECT_TRUE(StatusIsOurs(s));
  s.json("{");
  EXPECT_FALSE(StatusIsOurs(s));
  s.json("{\"a\":1}\n{\"b\":2}");
  EXPECT_FALSE(StatusIsOurs(s));
  s.json("[1]");
  EXPECT_FALSE(StatusIsOurs(s));
  s.json("{}");
  s.role("evil");
  EXPECT_FALSE(StatusIsOurs(s));
  EXPECT_TRUE(KnownStatusRole("replay"));
  EXPECT_TRUE(KnownStatusRole("learner"));
  EXPECT_FALSE(KnownStatusRole(""));
  EXPECT_EQ(SanitizeHost("h-1.example\"},\n{x"), "h-1.example_____x");
  EXPECT_EQ(SanitizeHost(std::string("a\0b", 3)), "a_b");

  s.role("actor");
  s.id(2);
  s.host("h\"1");
  s.pid(7);
  s.incarnation(9);
  s.seq_no(3);
  s.time_ns(11);
  s.json("{\"env_steps\":5}");
  EXPECT_EQ(StatusMetricsLine(s),
            "{\"time_ns\":11,\"role\":\"actor\",\"id\":2,\"host\":\"h_1\",\"pid\":7,\"incarnation\":9,\"seq_no\":3,"
            "\"status\":{\"env_steps\":5}}\n");
}

// Found by the wire fuzz targets (docs/FUZZING.md): a payload whose
// encapsulation header is not CDR made the generated deserialize throw
// (Fast DDS does not catch it: the taking process would terminate). The
// wrapper every endpoint registers turns it into "not a sample".
TEST(CheckedPubSubTypeTest, BadEncapsulationIsNotASample) {
  const unsigned char bytes[] = {0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  eprosima::fastrtps::rtps::SerializedPayload_t payload(sizeof bytes);
  std::memcpy(payload.data, bytes, sizeof bytes);
  payload.length = sizeof bytes;
  wire::TransitionBatch m;
  wire::TransitionBatchPubSubType plain;
  EXPECT_THROW(plain.deserialize(&payload, &m), eprosima::fastcdr::exception::Exception);
  CheckedPubSubType<wire::TransitionBatchPubSubType> checked;
  EXPECT_FALSE(checked.deserialize(&payload, &m));
  EXPECT_STREQ(checked.getName(), plain.getName()) << "same type name: interoperates with plain endpoints";
}

TEST(CheckedPubSubTypeTest, RoundTripsAWellFormedSample) {
  CheckedPubSubType<wire::WeightsPubSubType> type;
  wire::Weights w;
  w.version(3);
  w.parts().resize(1);
  w.parts()[0].name("policy");
  w.parts()[0].layout_hash(42);
  w.parts()[0].params({1.0f, 2.0f});
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&w)());
  ASSERT_TRUE(type.serialize(&w, &payload));
  wire::Weights back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_TRUE(back == w);
  payload.length -= 4;  // truncated: the generated code's own "false"
  EXPECT_FALSE(type.deserialize(&payload, &back));
}

}  // namespace
}  // namespace dtd3::dds
