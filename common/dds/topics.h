// The topic table: every topic of a run, declared once, with its sample
// type, its channel (the QoS, docs/QOS.md), the queue depths of its writer
// and its readers, and which roles write and read it (the grants of secure
// mode, deploy/security/make_pki.sh, are checked against this table by
// topics_test). Endpoints are opened only through these constants
// (TypedWriter / TypedReader take a Topic), so a name, a type and a QoS
// cannot disagree between the two ends. docs/ARCHITECTURE.md, "Topics".
//
// Include only from service .cc files, tools and tests: it pulls in the
// generated Fast DDS types.
#ifndef DTD3_COMMON_DDS_TOPICS_H_
#define DTD3_COMMON_DDS_TOPICS_H_

#include <array>
#include <cstdint>
#include <string_view>

#include "common/dds/qos.h"
#include "common/dds/security.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::dds {

// A set of SecurityRole values, as bits.
using RoleSet = uint8_t;
constexpr RoleSet RoleBit(SecurityRole role) { return static_cast<RoleSet>(1u << static_cast<unsigned>(role)); }
constexpr RoleSet kLearnerRole = RoleBit(SecurityRole::kLearner);
constexpr RoleSet kReplayRole = RoleBit(SecurityRole::kReplay);
constexpr RoleSet kActorRole = RoleBit(SecurityRole::kActor);
constexpr RoleSet kObserverRole = RoleBit(SecurityRole::kObserver);

// What the table says of one topic, whatever its type.
struct TopicInfo {
  std::string_view name;  // the DDS topic is "<run_namespace>/<name>"
  Channel channel;
  int writer_depth;  // WriterQos(channel, depth)
  int reader_depth;  // ReaderQos(channel, depth)
  RoleSet writers;   // the roles that publish it
  RoleSet readers;   // the roles that subscribe to it
};

// One topic with its sample type T and the generated PubSubType.
template <typename T, typename PubSubT>
struct Topic {
  using Sample = T;
  using PubSub = PubSubT;
  TopicInfo info;
};

namespace topics {

// Actor -> replay: batches of transitions (backpressure on a full reader).
inline constexpr Topic<wire::TransitionBatch, wire::TransitionBatchPubSubType> kTransitions{
    {"transitions", Channel::kStream, 64, 256, kActorRole, kReplayRole}};
// Actor -> learner: one report per finished episode (the learner's J_c).
inline constexpr Topic<wire::EpisodeReport, wire::EpisodeReportPubSubType> kEpisodes{
    {"episodes", Channel::kStream, 256, 256, kActorRole, kLearnerRole}};
// Actor -> learner: ATREM training windows (online ATREM only).
inline constexpr Topic<wire::AtremSamples, wire::AtremSamplesPubSubType> kAtremSamples{
    {"atrem_samples", Channel::kStream, 64, 64, kActorRole, kLearnerRole}};
// Learner -> replay: what to sample next.
inline constexpr Topic<wire::SampleRequest, wire::SampleRequestPubSubType> kSampleRequests{
    {"sample_requests", Channel::kStream, 64, 64, kLearnerRole, kReplayRole}};
// Learner -> replay: new priorities of sampled items.
inline constexpr Topic<wire::PriorityUpdate, wire::PriorityUpdatePubSubType> kPriorities{
    {"priorities", Channel::kStream, 64, 64, kLearnerRole, kReplayRole}};
// Replay -> learner: the sampled batches, one per request. The writer keeps
// the newest 64 (kReply: a killed learner cannot block it), as many as a
// learner may have requests in flight (config::kMaxRequestsInFlight).
inline constexpr Topic<wire::SampleBatch, wire::SampleBatchPubSubType> kSampleBatches{
    {"sample_batches", Channel::kReply, 64, 16, kReplayRole, kLearnerRole}};
// Replay -> actors: how many more transitions each actor may insert. The
// reader keeps 32, so a second writer publishing a few times faster cannot
// push the replay server's credits out before the actor takes them (a flood
// of more than 32 between two takes still can).
inline constexpr Topic<wire::InsertCredit, wire::InsertCreditPubSubType> kInsertCredits{
    {"insert_credits", Channel::kLatest, 32, 32, kReplayRole, kActorRole}};
// Learner -> actors: the newest policy (and ATREM) weights. The reader keeps
// one bundle (the newest is all an actor applies; a bundle is 582 KB): a
// forger flooding the topic can keep the genuine bundles from an actor while
// it floods (a denial of service open DDS cannot prevent) but never get one
// of its own applied (signed weights, docs/SECURITY.md).
inline constexpr Topic<wire::Weights, wire::WeightsPubSubType> kWeights{
    {"weights", Channel::kLatest, 32, 1, kLearnerRole, kActorRole}};
// Every role -> observers (dtd3 launch, dtd3 monitor, benches): periodic status.
inline constexpr Topic<wire::Status, wire::StatusPubSubType> kStatus{
    {"status", Channel::kStatus, 32, 64, kLearnerRole | kReplayRole | kActorRole, kObserverRole}};

inline constexpr std::array<TopicInfo, 9> kAll = {
    kTransitions.info,   kEpisodes.info,      kAtremSamples.info, kSampleRequests.info, kPriorities.info,
    kSampleBatches.info, kInsertCredits.info, kWeights.info,      kStatus.info,
};

}  // namespace topics
}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_TOPICS_H_
