// Removes the Fast DDS shared-memory segments of processes that are gone.
//
// Each participant on the shm transport owns a segment /dev/shm/fastrtps_<id>
// and holds a lock on fastrtps_<id>_el while it lives. A process killed by
// a signal cannot remove them, and Fast DDS does not remove another's, so
// every SIGKILLed role leaves its segment behind (found by deploy/soak.sh).
// A segment whose lock nobody holds belongs to nobody (the same test as
// Fast DDS's `fastdds shm clean`): `dtd3 launch` removes those created
// since it started, once all its roles have stopped (not while they run:
// their transports may still refer to a dead peer's segment). Files younger
// than `min_age` are left alone, so a participant still creating its
// segment is never raced; files older than `since` are another run's. A
// participant's own port segments (fastrtps_port<N>, with their lock file
// and named mutex) go the same way when no live listener holds their lock;
// a domain's shared ports (7400 + 250 domain, and + 1) stay.
#ifndef DTD3_COMMON_DDS_SHM_SWEEP_H_
#define DTD3_COMMON_DDS_SHM_SWEEP_H_

#include <chrono>
#include <string>
#include <vector>

namespace dtd3::dds {

// The state of a Fast DDS lock file (a segment's or a port listener's
// `..._el`): held by a live process (an flock), free (its owner is gone),
// or missing. Probing takes a shared lock for an instant, as Fast DDS's own
// check does with an exclusive one.
enum class ShmLock { kMissing, kFree, kHeld };
ShmLock ShmLockState(const std::string& lock_path);

// N of a Fast DDS port file's name "fastrtps_port<N><suffix>" (suffix ""
// for the port's segment, "_el" for its listener's lock file), else -1.
int ShmPortOfFile(const std::string& name, const std::string& suffix = "");

// The ports N whose segment "/dev/shm/fastrtps_port<N>" is mapped in
// `proc_maps` (the text of /proc/<pid>/maps) but was removed from
// /dev/shm: the kernel marks such a mapping " (deleted)". A listener whose
// own port is in this list is deaf to every peer that opens the port
// after the removal (DdsContext's watchdog, docs/QOS.md).
std::vector<int> DeletedShmPorts(const std::string& proc_maps);

// Returns how many segments it removed (each with its lock file; ports
// with their named mutex too).
int RemoveDeadShmSegments(const std::string& dir = "/dev/shm", std::chrono::seconds min_age = std::chrono::seconds(10),
                          std::chrono::system_clock::time_point since = {});

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_SHM_SWEEP_H_
