// DdsContext: one Fast DDS participant per process with one publisher and
// one subscriber, topics named "<run_namespace>/<topic>" so runs sharing a
// domain never mix (docs/QOS.md).
//
// Transport selection (TransportConfig):
//   * profiles_file (or FASTRTPS_DEFAULT_PROFILES_FILE) set: the participant
//     comes from that XML file's profile `participant_profile`;
//   * otherwise a built-in profile by name: "shm" (shared memory only, 16 MB
//     segments, 2 MB messages: same-host clusters), "udp" (UDPv4 with 4 MB
//     socket buffers: many hosts), "default" (Fast DDS builtin transports).
//   * discovery_server ("IP:PORT[;IP:PORT...]") set: whatever the profile,
//     the participant discovers its peers through those Fast DDS discovery
//     servers (`fastdds discovery -i <position> -l IP -p PORT`) instead of
//     multicast; needs a UDP transport (docs/MULTIHOST.md).
// Secure mode (transport.security_dir set): the participant presents the
// certificate and permissions of `role` (security.h); without it `role` is
// unused. Construction throws std::invalid_argument for a bad transport
// setting (e.g. a missing security file) and std::runtime_error if the
// participant cannot be made.
// Thread-safe after construction (Fast DDS entities are).
#ifndef DTD3_COMMON_DDS_DDS_CONTEXT_H_
#define DTD3_COMMON_DDS_DDS_CONTEXT_H_

#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/security.h"
#include "common/util/mutex.h"
#include "idl/config.pb.h"

namespace dtd3::dds {

class DdsContext {
 public:
  DdsContext(const config::TransportConfig& transport, const std::string& participant_name,
             SecurityRole role = SecurityRole::kObserver);
  ~DdsContext();
  DdsContext(const DdsContext&) = delete;
  DdsContext& operator=(const DdsContext&) = delete;

  // Registers `type` once and returns the namespaced topic (created once).
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);

  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  const std::string& run_namespace() const { return namespace_; }
  // Name of the transport profile in use (with ", secure as <role>" in
  // secure mode), for logs.
  const std::string& profile() const { return profile_; }
  bool secure() const { return secure_; }

  // The shm profile's own ports of this participant: the discovery and the
  // data port it alone listens on (empty on other profiles, or when Fast
  // DDS chose the participant id).
  const std::vector<int>& own_shm_ports() const { return own_shm_ports_; }
  // Those own ports whose segment was removed from /dev/shm under this
  // process (DeletedShmPorts of /proc/self/maps). Fast DDS removes and
  // makes anew the port of a listener that does not answer its health
  // check, such as a process stopped (SIGSTOP, a debugger) longer than the
  // check's timeout: this process then listens on a segment nobody can
  // open any more, and every peer that comes later never reaches it
  // (docs/QOS.md, "A stopped process's ports").
  std::vector<int> OrphanedShmPorts() const;
  // Checks OrphanedShmPorts every `period` on a thread of its own and, the
  // first time any is found, logs it and calls util::RequestRestart(): the
  // role stops as on SIGTERM and exits for launch to start it again, found
  // by every peer. For the role processes (not for tests that share a
  // process). No-op without own shm ports.
  void WatchOwnShmPorts(std::chrono::milliseconds period = std::chrono::seconds(2));

 private:
  void WatchLoop(std::chrono::milliseconds period);

  std::string namespace_;
  std::string profile_;
  bool secure_ = false;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::vector<int> own_shm_ports_;
  util::Mutex mu_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_ GUARDED_BY(mu_);
  util::Mutex watch_mu_;
  util::CondVar watch_cv_;
  bool watch_stop_ GUARDED_BY(watch_mu_) = false;
  std::thread watch_;
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_DDS_CONTEXT_H_
