// TypedReader::Take's reception time is when a sample reached the reader,
// not when the loop took it: dds::SourcePin judges a writer's silence by
// it, so a reader loop that pauses and then takes a backlog does not see
// the genuine writer as silent.
#include "common/dds/endpoints.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/checked_type.h"
#include "common/dds/dds_context.h"
#include "common/dds/qos.h"
#include "common/dds/topics.h"
#include "common/dds/wire_checks.h"
#include "idl/config.pb.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::dds {
namespace {

using namespace std::chrono_literals;

TEST(EndpointsTest, ReceptionTimeIsWhenTheSampleArrivedNotWhenItWasTaken) {
  config::TransportConfig transport;
  transport.set_domain_id(1 + getpid() % 230);
  transport.set_run_namespace("ep" + std::to_string(getpid()));
  DdsContext a(transport, "writer"), b(transport, "reader");
  TypedWriter<wire::InsertCredit, wire::InsertCreditPubSubType> writer(&a, topics::kInsertCredits);
  TypedReader<wire::InsertCredit, wire::InsertCreditPubSubType> reader(&b, topics::kInsertCredits);
  ASSERT_TRUE(writer.WaitForMatch(1, 10s).ok());
  for (int i = 0; i < 1000 && reader.matched() < 1; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_GE(reader.matched(), 1);
  wire::InsertCredit c;
  c.layout_hash(kInsertCreditVersion);
  c.seq_no(1);
  ASSERT_TRUE(writer.Write(c).ok());
  std::this_thread::sleep_for(1500ms);  // the reader's loop is busy elsewhere
  const auto taken = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::system_clock::now().time_since_epoch());
  std::chrono::nanoseconds received{0};
  uint64_t from = 0;
  ASSERT_EQ(reader.Take(
                [&](wire::InsertCredit&, uint64_t w, std::chrono::nanoseconds at) {
                  from = w;
                  received = at;
                },
                1s),
            1);
  EXPECT_NE(from, 0u);
  EXPECT_GT(taken - received, 750ms) << "the reception time is the time of the take";
  EXPECT_LT(taken - received, 5s);
}

// A write that cannot be queued says why: DEADLINE_EXCEEDED naming the
// topic when the reader's queue stays full, CANCELLED when the writer's
// stop token is set (a stopping service does not wait out its timeout).
TEST(EndpointsTest, AWriteThatCannotBeQueuedSaysWhy) {
  config::TransportConfig transport;
  transport.set_domain_id(1 + (getpid() * 13) % 230);
  transport.set_run_namespace("ew" + std::to_string(getpid()));
  DdsContext a(transport, "writer"), b(transport, "reader");
  util::StopSource stop;
  TypedWriter<wire::EpisodeReport, wire::EpisodeReportPubSubType> writer(&a, topics::kEpisodes, 4, stop.token());
  // A reader that never takes, with a KEEP_ALL queue of 4 (the service
  // readers' ceiling is 65,536, common/dds/qos.cc): the writer's history
  // fills behind it, then writes block.
  namespace fdds = eprosima::fastdds::dds;
  fdds::DataReaderQos qos = ReaderQos(Channel::kStream, 4);
  qos.resource_limits().max_samples = qos.resource_limits().max_samples_per_instance = 4;
  fdds::DataReader* reader = b.subscriber()->create_datareader(
      b.GetTopic(std::string(topics::kEpisodes.info.name),
                 fdds::TypeSupport(new CheckedPubSubType<wire::EpisodeReportPubSubType>())),
      qos);
  ASSERT_NE(reader, nullptr);
  ASSERT_TRUE(writer.WaitForMatch(1, 10s).ok());
  const util::Status unmatched = writer.WaitForMatch(2, 50ms);
  EXPECT_EQ(unmatched.code(), util::StatusCode::kDeadlineExceeded);
  EXPECT_NE(unmatched.message().find("1 of 2 readers"), std::string::npos) << unmatched;
  wire::EpisodeReport e;
  util::Status st;
  int queued = 0;
  for (; queued < 200 && (st = writer.Write(e, 50ms)).ok(); ++queued) {
  }
  ASSERT_FALSE(st.ok()) << queued << " samples queued to a reader that never takes";
  EXPECT_EQ(st.code(), util::StatusCode::kDeadlineExceeded) << st;
  EXPECT_NE(st.message().find("episodes"), std::string::npos) << st;
  stop.RequestStop();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(writer.Write(e, 10s).code(), util::StatusCode::kCancelled);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s) << "a stopped writer waited out its timeout";
  b.subscriber()->delete_datareader(reader);
}

// The domain's shared discovery port on shared memory can be lost to a
// killed process (docs/QOS.md, "The shared discovery port"); here it is
// lost for good by removing its segment, so the first participant keeps
// listening on a segment no newcomer ever writes to. The second one must
// still find it, by announcing itself straight to the first one's port.
TEST(DdsContextTest, ANewParticipantIsFoundWhenTheSharedDiscoveryPortIsLost) {
  config::TransportConfig transport;
  transport.set_domain_id(1 + getpid() % 230);
  transport.set_run_namespace("lost" + std::to_string(getpid()));
  transport.set_participant_profile("shm");
  DdsContext a(transport, "first");
  TypedWriter<wire::InsertCredit, wire::InsertCreditPubSubType> writer(&a, topics::kInsertCredits);
  const std::string port = "/dev/shm/fastrtps_port" + std::to_string(7400 + 250 * transport.domain_id());
  ASSERT_EQ(std::remove(port.c_str()), 0) << port << " should exist: the first participant listens on it";
  DdsContext b(transport, "second");
  TypedReader<wire::InsertCredit, wire::InsertCreditPubSubType> reader(&b, topics::kInsertCredits);
  EXPECT_TRUE(writer.WaitForMatch(1, 10s).ok()) << "the second participant was never found";
  for (int i = 0; i < 500 && reader.matched() < 1; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_GE(reader.matched(), 1);
}

// A peer whose health check a listener does not answer (a process stopped
// past the check's timeout) removes the listener's port and makes it anew;
// the listener keeps a segment nobody can open any more. Here the removal
// is done by hand: the participant must see its own port cut off (the
// watchdog then restarts the role), and not a port it does not own.
TEST(DdsContextTest, AnOwnPortRemovedUnderTheParticipantIsFoundCutOff) {
  config::TransportConfig transport;
  transport.set_domain_id(1 + (getpid() * 17) % 230);
  transport.set_run_namespace("cut" + std::to_string(getpid()));
  transport.set_participant_profile("shm");
  DdsContext a(transport, "listener");
  ASSERT_EQ(a.own_shm_ports().size(), 2u);
  EXPECT_TRUE(a.OrphanedShmPorts().empty());
  const std::string shared = "/dev/shm/fastrtps_port" + std::to_string(7400 + 250 * transport.domain_id());
  ASSERT_EQ(std::remove(shared.c_str()), 0) << shared;
  EXPECT_TRUE(a.OrphanedShmPorts().empty()) << "the shared discovery port is not this participant's own";
  const int own = a.own_shm_ports().front();
  const std::string port = "/dev/shm/fastrtps_port" + std::to_string(own);
  ASSERT_EQ(std::remove(port.c_str()), 0) << port << " should exist: the participant listens on it";
  EXPECT_EQ(a.OrphanedShmPorts(), std::vector<int>{own});
}

}  // namespace
}  // namespace dtd3::dds
