#include "common/dds/dds_context.h"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "common/config/config.h"
#include "common/dds/shm_sweep.h"
#include "common/util/shutdown.h"

namespace dtd3::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastdds::rtps;

namespace {

constexpr uint32_t kShmSegmentBytes = 16u << 20;    // 16 MB segment (docs/QOS.md)
// An actor receives weights (< 1 MB), credits and little else: its segment
// holds 8 of the largest, and costs half the resident memory.
constexpr uint32_t kShmActorSegmentBytes = 8u << 20;
constexpr uint32_t kShmMaxMessageBytes = 2u << 20;  // 2 MB message, <= segment
constexpr uint32_t kUdpSocketBufferBytes = 4u << 20;

// Discovery tuned for processes that come and go: announce often at start
// (the default 5 x 100 ms is easily missed while peers are still starting,
// and the next announcement is 3 s later) and every second after that; a
// participant silent for 10 s (a killed actor) is dropped.
void TuneDiscovery(fdds::DomainParticipantQos* qos) {
  auto& d = qos->wire_protocol().builtin.discovery_config;
  d.initial_announcements.count = 20;
  d.initial_announcements.period = {0, 100 * 1000 * 1000};
  d.leaseDuration_announcementperiod = {1, 0};
  d.leaseDuration = {10, 0};
}

fdds::DomainParticipantQos BuiltinProfile(const std::string& name, const std::string& participant_name,
                                          SecurityRole role) {
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(participant_name);
  TuneDiscovery(&qos);
  // Fast DDS preallocates (and zero-fills) one send buffer of the largest
  // message per thread that may send: 10 x 2 MB = 20 MB resident in every
  // process, a quarter of a lean actor's memory. Two to start with, more
  // only when more threads send at once (kept once made).
  qos.allocation().send_buffers.preallocated_number = 2;
  qos.allocation().send_buffers.dynamic = true;
  if (name == "shm") {
    auto shm = std::make_shared<frtps::SharedMemTransportDescriptor>();
    shm->segment_size(role == SecurityRole::kActor ? kShmActorSegmentBytes : kShmSegmentBytes);
    shm->max_message_size(kShmMaxMessageBytes);
    qos.transport().user_transports.push_back(shm);
    qos.transport().use_builtin_transports = false;
  } else if (name == "udp") {
    auto udp = std::make_shared<frtps::UDPv4TransportDescriptor>();
    udp->sendBufferSize = kUdpSocketBufferBytes;
    udp->receiveBufferSize = kUdpSocketBufferBytes;
    qos.transport().user_transports.push_back(udp);
    qos.transport().use_builtin_transports = false;
    qos.transport().send_socket_buffer_size = kUdpSocketBufferBytes;
    qos.transport().listen_socket_buffer_size = kUdpSocketBufferBytes;
  } else if (name != "default") {
    throw config::ConfigError("transport.participant_profile (" + name +
                              ") must be shm, udp or default when no profiles file is given");
  }
  return qos;
}

// Fast DDS 2.9 hands a SIGKILLed participant's participant id, and with it
// its shared-memory ports, to the next participant that asks for one; that
// one finds the ports left by a dead owner and removes their segments,
// while live peers that wrote to the dead one keep its segments mapped and
// write into them: the new participant is matched but never hears them
// (seen in 4 of 9 learner restarts; eProsima/Fast-DDS PR 4728, fixed after
// 2.9). A port's listener holds an flock()ed file
// /dev/shm/fastrtps_port<N>_el, but a killed one's file does not stay:
// Fast DDS removes it when a peer checks the port, so an id whose files are
// gone may still be mapped stale by a live peer (seen in the chaos soak: a
// restarted actor took such an id, and the replay server's credits never
// reached it). So a participant of the shm profile takes the ids of its
// domain in turn, from a counter every process of the domain shares
// (/dev/shm/dtd3_shm_ids_<domain>, read and advanced under an flock held
// until the participant exists): an id comes back only after kMaxShmIds
// others, long after any peer that knew its last owner dropped it. Ids whose
// ports still have a lock file, and ids whose ports are some domain's
// shared ports (7400 + 250 k and + 1), are skipped. The ports of ids past
// the domain's first 120 lie in the next domains' ranges; a participant
// there skips them the same way (or, under Fast DDS's own choice, finds
// them locked and takes another).
constexpr int kMaxShmIds = 4000;

bool ShmPortUnused(int port) {
  const std::string lock_file = "/dev/shm/fastrtps_port" + std::to_string(port) + "_el";
  return ::access(lock_file.c_str(), F_OK) != 0;
}

bool IdHitsSharedPort(int id) { return id % 125 == 120; }  // 10 + 2 id == 0 (mod 250)

class ShmIdCounter {
 public:
  explicit ShmIdCounter(int domain_id) {
    const std::string path = "/dev/shm/dtd3_shm_ids_" + std::to_string(domain_id);
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~ShmIdCounter() {
    if (fd_ < 0) return;
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  ShmIdCounter(const ShmIdCounter&) = delete;
  ShmIdCounter& operator=(const ShmIdCounter&) = delete;

  // The next id in turn; without the file (another user's, or no /dev/shm),
  // one derived from the pid.
  uint64_t Next() const {
    uint64_t v = 0;
    if (fd_ >= 0 && ::pread(fd_, &v, sizeof v, 0) == static_cast<ssize_t>(sizeof v)) return v;
    return (static_cast<uint64_t>(::getpid()) * 0x9E3779B97F4A7C15ull) >> 32;
  }
  // Best effort: a failed write only means the next process may probe
  // this id first, and find its lock file.
  void Store(uint64_t v) const {
    if (fd_ >= 0) (void)!::pwrite(fd_, &v, sizeof v, 0);
  }

 private:
  int fd_ = -1;
};

// The built-in discovery of a new participant on shared memory goes
// through one port the whole domain shares (7400 + 250 domain), and that
// port does not survive every SIGKILL in Fast DDS 2.9: a listener killed
// while it was not waiting is never found dead, and the port's ring, which
// keeps every message until each listener has taken it, then fills and
// drops every announcement, or its segment is made anew under participants
// that keep the old one. Participants already matched keep talking over
// their own ports; a new one is never found (seen as a restarted replay
// server the learner and the actors never matched, docs/QOS.md). So a
// participant of the shm profile also announces itself straight to the
// discovery port of every live participant of its domain, found by the
// lock a live listener holds on its port's file /dev/shm/fastrtps_port<N>_el
// (flock()ed, as Fast DDS does); each of those answers on the new one's
// port, and any that comes later finds this one the same way.

// The discovery ports (base + 2 id, id < max_ids) whose listener is alive.
std::vector<int> LiveShmDiscoveryPorts(int base, int max_ids) {
  std::vector<int> ports;
  std::error_code ec;
  for (const std::filesystem::directory_entry& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const int port = ShmPortOfFile(e.path().filename().string(), "_el");
    if (port < base || port >= base + 2 * max_ids || (port - base) % 2 != 0) continue;
    if (ShmLockState(e.path().string()) == ShmLock::kHeld) ports.push_back(port);
  }
  return ports;
}

void AnnounceToLiveShmParticipants(int domain_id, int base, int max_ids, fdds::DomainParticipantQos* qos) {
  auto& builtin = qos->wire_protocol().builtin;
  if (builtin.discovery_config.discoveryProtocol != eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE) return;
  auto shm_locator = [](int port, char kind) {
    eprosima::fastrtps::rtps::Locator_t l;
    l.kind = LOCATOR_KIND_SHM;
    l.port = static_cast<uint32_t>(port);
    l.address[0] = static_cast<eprosima::fastrtps::rtps::octet>(kind);  // 'M'ulticast or 'U'nicast (as Fast DDS)
    return l;
  };
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(shm_locator(7400 + 250 * domain_id, 'M'));  // the default peer
  for (const int port : LiveShmDiscoveryPorts(base, max_ids)) builtin.initialPeersList.push_back(shm_locator(port, 'U'));
}

fdds::DomainParticipant* CreateWithUnusedShmPorts(fdds::DomainParticipantFactory* factory, int domain_id,
                                                  fdds::DomainParticipantQos* qos, std::vector<int>* own_ports) {
  const int base = 7400 + 250 * domain_id + 10;
  const int max_ids = std::clamp((65535 - base - 1) / 2, 1, kMaxShmIds);  // ports stay below 65536
  AnnounceToLiveShmParticipants(domain_id, base, max_ids, qos);
  const ShmIdCounter counter(domain_id);  // held until the participant exists
  const uint64_t first = counter.Next();
  for (int k = 0; k < max_ids; ++k) {
    const int id = static_cast<int>((first + static_cast<uint64_t>(k)) % static_cast<uint64_t>(max_ids));
    if (IdHitsSharedPort(id) || !ShmPortUnused(base + 2 * id) || !ShmPortUnused(base + 2 * id + 1)) continue;
    qos->wire_protocol().participant_id = id;
    if (auto* p = factory->create_participant(domain_id, *qos)) {
      counter.Store(first + static_cast<uint64_t>(k) + 1);
      *own_ports = {base + 2 * id, base + 2 * id + 1};  // discovery (metatraffic) and data unicast
      return p;
    }
  }
  qos->wire_protocol().participant_id = -1;  // every id taken or left behind: Fast DDS's own choice
  return factory->create_participant(domain_id, *qos);
}

// transport.discovery_server set: this participant is a discovery-server
// CLIENT instead of announcing itself by multicast (docs/MULTIHOST.md). The
// list is parsed by Fast DDS's own ROS_DISCOVERY_SERVER parser, so entry i
// is the server with GUID prefix 44.53.<i>.5f.45.50.52.4f.53.49.4d.41, the
// one `fastdds discovery -i <i>` starts. CLIENT (not SUPER_CLIENT): the
// server sends a client only the endpoints that match its own, which is all
// any role or the monitor needs. The servers relay discovery only; user
// data flows between the participants directly (unicast UDP). The
// transient-local `weights` and `status` topics still hand a client that
// (re)joins late the current weights and statuses once it is matched.
void UseDiscoveryServers(const std::string& servers, fdds::DomainParticipantQos* qos) {
  if (servers.empty()) return;
  auto& d = qos->wire_protocol().builtin.discovery_config;
  d.m_DiscoveryServers.clear();
  if (!frtps::load_environment_server_info(servers, d.m_DiscoveryServers) || d.m_DiscoveryServers.empty()) {
    throw config::ConfigError("transport.discovery_server (\"" + servers +
                              "\") must be IPv4:PORT entries separated by ';'");
  }
  d.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  // A client pings its servers every 450 ms until they answer (the default):
  // a server started (or restarted) after its clients is found within half
  // a second.
  d.discoveryServer_client_syncperiod = {0, 450 * 1000 * 1000};
}

}  // namespace

DdsContext::DdsContext(const config::TransportConfig& transport, const std::string& participant_name,
                       SecurityRole role)
    : namespace_(transport.run_namespace()), profile_(transport.participant_profile()) {
  secure_ = !transport.security_dir().empty();
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  std::string profiles_file = transport.profiles_file();
  if (profiles_file.empty()) {
    if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE")) profiles_file = env;
  }
  if (!profiles_file.empty()) {
    if (factory->load_XML_profiles_file(profiles_file) != ReturnCode_t::RETCODE_OK) {
      throw config::ConfigError("transport.profiles_file (" + profiles_file + ") cannot be loaded as Fast DDS XML");
    }
    fdds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(profile_, qos) != ReturnCode_t::RETCODE_OK) {
      throw config::ConfigError("transport.participant_profile (" + profile_ + ") is not a participant profile in " +
                                profiles_file);
    }
    qos.name(participant_name);
    if (secure_) ApplySecurity(transport.security_dir(), role, &qos);
    UseDiscoveryServers(transport.discovery_server(), &qos);
    participant_ = factory->create_participant(transport.domain_id(), qos);
    profile_ += " (" + profiles_file + ")";
  } else {
    fdds::DomainParticipantQos qos = BuiltinProfile(profile_, participant_name, role);
    if (secure_) ApplySecurity(transport.security_dir(), role, &qos);
    UseDiscoveryServers(transport.discovery_server(), &qos);
    if (profile_ == "shm") {
      participant_ = CreateWithUnusedShmPorts(factory, transport.domain_id(), &qos, &own_shm_ports_);
    } else {
      participant_ = factory->create_participant(transport.domain_id(), qos);
    }
  }
  if (!transport.discovery_server().empty()) profile_ += ", discovery server " + transport.discovery_server();
  if (secure_) profile_ += std::string(", secure as ") + SecurityRoleName(role);
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant on domain " + std::to_string(transport.domain_id()) +
                             " with profile " + profile_ +
                             (secure_ ? " (in secure mode: check the files of transport.security_dir with `openssl "
                                        "smime -verify -text -CAfile permissions_ca.pem -in <file>.p7s`; "
                                        "certificates and permissions must be valid now)"
                                      : ""));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("cannot create DDS publisher/subscriber");
  }
}

DdsContext::~DdsContext() {
  if (watch_.joinable()) {
    {
      util::MutexLock lock(watch_mu_);
      watch_stop_ = true;
    }
    watch_cv_.NotifyAll();
    watch_.join();
  }
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

std::vector<int> DdsContext::OrphanedShmPorts() const {
  if (own_shm_ports_.empty()) return {};
  std::ifstream in("/proc/self/maps");
  std::ostringstream maps;
  maps << in.rdbuf();
  std::vector<int> orphaned;
  for (const int port : DeletedShmPorts(maps.str())) {
    if (std::find(own_shm_ports_.begin(), own_shm_ports_.end(), port) != own_shm_ports_.end()) {
      orphaned.push_back(port);
    }
  }
  return orphaned;
}

void DdsContext::WatchOwnShmPorts(std::chrono::milliseconds period) {
  if (own_shm_ports_.empty() || watch_.joinable()) return;
  watch_ = std::thread([this, period] { WatchLoop(period); });
}

void DdsContext::WatchLoop(std::chrono::milliseconds period) {
  util::UniqueLock lock(watch_mu_);
  while (!watch_stop_) {
    watch_cv_.WaitUntil(lock, std::chrono::steady_clock::now() + period);
    if (watch_stop_) return;
    const std::vector<int> orphaned = OrphanedShmPorts();
    if (orphaned.empty()) continue;
    spdlog::error(
        "dds: the shared-memory port {} this process listens on was removed and made anew by a peer (this "
        "process did not answer its health check: stopped?); peers that start from now on would never reach "
        "it, so it stops to be started again (docs/QOS.md)",
        orphaned.front());
    util::RequestRestart();
    return;
  }
}

fdds::Topic* DdsContext::GetTopic(const std::string& name, fdds::TypeSupport type) {
  util::MutexLock lock(mu_);
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  if (participant_->find_type(type.get_type_name()).empty()) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register DDS type " + type.get_type_name());
    }
  }
  fdds::Topic* topic =
      participant_->create_topic(namespace_ + "/" + name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create DDS topic " + namespace_ + "/" + name);
  topics_[name] = topic;
  return topic;
}

}  // namespace dtd3::dds
