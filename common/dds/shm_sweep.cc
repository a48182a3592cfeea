#include "common/dds/shm_sweep.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <ctime>
#include <filesystem>
#include <system_error>

namespace dtd3::dds {
namespace {

// "fastrtps_" followed by 16 hex digits: a participant's segment.
bool IsParticipantSegment(const std::string& name) {
  static const std::string kPrefix = "fastrtps_";
  if (name.size() != kPrefix.size() + 16 || name.compare(0, kPrefix.size(), kPrefix) != 0) return false;
  for (size_t i = kPrefix.size(); i < name.size(); ++i) {
    if (!std::isxdigit(static_cast<unsigned char>(name[i]))) return false;
  }
  return true;
}

// A participant's own port (7400 + 250 domain + 10 + 2 id, and + 1), not
// a domain's shared ports (7400 + 250 domain, and + 1).
bool IsParticipantPort(const std::string& name) {
  const int port = ShmPortOfFile(name);
  return port >= 7400 && (port - 7400) % 250 >= 2;
}

// Older than `age`, and changed at or after `since`.
bool AgeBetween(const std::string& path, std::chrono::seconds age, std::chrono::system_clock::time_point since) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return false;
  return std::time(nullptr) - st.st_mtime >= age.count() &&
         st.st_mtime >= std::chrono::system_clock::to_time_t(since);
}

}  // namespace

ShmLock ShmLockState(const std::string& lock_path) {
  const int fd = ::open(lock_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? ShmLock::kMissing : ShmLock::kHeld;  // unreadable: cannot tell, so held
  ShmLock state = ShmLock::kHeld;
  if (::flock(fd, LOCK_SH | LOCK_NB) == 0) {
    ::flock(fd, LOCK_UN);
    state = ShmLock::kFree;
  } else if (errno != EWOULDBLOCK) {
    state = ShmLock::kFree;  // not a lock anyone could hold
  }
  ::close(fd);
  return state;
}

int ShmPortOfFile(const std::string& name, const std::string& suffix) {
  static const std::string kPrefix = "fastrtps_port";
  if (name.size() <= kPrefix.size() + suffix.size() || name.size() > kPrefix.size() + 5 + suffix.size() ||
      name.compare(0, kPrefix.size(), kPrefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return -1;
  }
  int port = 0;
  for (size_t i = kPrefix.size(); i < name.size() - suffix.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return -1;
    port = 10 * port + (name[i] - '0');
  }
  return port;
}

std::vector<int> DeletedShmPorts(const std::string& proc_maps) {
  static const std::string kDir = "/dev/shm/", kDeleted = " (deleted)";
  std::vector<int> ports;
  size_t start = 0;
  while (start < proc_maps.size()) {
    size_t end = proc_maps.find('\n', start);
    if (end == std::string::npos) end = proc_maps.size();
    const std::string line = proc_maps.substr(start, end - start);
    start = end + 1;
    const size_t at = line.find(kDir + "fastrtps_port");
    if (at == std::string::npos || line.size() < kDeleted.size() ||
        line.compare(line.size() - kDeleted.size(), kDeleted.size(), kDeleted) != 0) {
      continue;
    }
    const size_t name_at = at + kDir.size();  // "fastrtps_port<N>"
    const std::string file = line.substr(name_at, line.size() - kDeleted.size() - name_at);
    const int port = ShmPortOfFile(file);
    if (port >= 0 && std::find(ports.begin(), ports.end(), port) == ports.end()) ports.push_back(port);
  }
  return ports;
}

int RemoveDeadShmSegments(const std::string& dir, std::chrono::seconds min_age,
                          std::chrono::system_clock::time_point since) {
  namespace fs = std::filesystem;
  std::error_code ec;
  int removed = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!IsParticipantSegment(name)) continue;
    const std::string segment = e.path().string(), lock = segment + "_el";
    if (!AgeBetween(lock, min_age, since) || !AgeBetween(segment, min_age, {}) ||
        ShmLockState(lock) != ShmLock::kFree) {
      continue;
    }
    std::error_code rm;
    fs::remove(segment, rm);
    fs::remove(lock, rm);
    ++removed;
  }
  // A participant's own ports: the segment, its listener's lock file (gone
  // already if a peer found the listener dead) and its named mutex. Since
  // participants take new ids in turn (dds_context.cc), a killed one's
  // ports are never taken again and would stay for good.
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!IsParticipantPort(name)) continue;
    const std::string segment = e.path().string(), lock = segment + "_el";
    if (!AgeBetween(segment, min_age, since)) continue;
    if (ShmLockState(lock) == ShmLock::kHeld) continue;
    std::error_code rm;
    fs::remove(segment, rm);
    fs::remove(lock, rm);
    fs::remove(fs::path(dir) / ("sem." + name + "_mutex"), rm);
    ++removed;
  }
  return removed;
}

}  // namespace dtd3::dds
