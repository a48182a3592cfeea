// MonitorTable: what `dtd3 monitor` knows about a run, from the status
// messages it has heard: the last status of every process, its age, whether
// it is lost (silent for more than `lost_after_periods` status periods),
// and each actor's policy lag (the learner's weights version minus the
// version the actor acts with).
//
// Transport-free: the monitor command feeds it statuses read from DDS;
// tests feed it by hand with explicit times.
//
// A process is keyed by (role, id, host): a new incarnation there replaces
// the old one (a restart), two hosts running "actor 0" are two rows.
// Policy lag (docs/ARCHITECTURE.md, "Weights"): versions are counted per
// learner incarnation. An actor acting with the learner's current
// incarnation lags `weights_version - policy_version`, or 0 if its version
// is the newer one (the two statuses are sampled at different moments: the
// actor applied weights published after the learner's last status); one
// acting with an older incarnation, or none yet (policy_incarnation 0),
// lags the whole `weights_version` of the current one; with no learner
// heard, or an actor on a newer incarnation than the learner heard (a
// restarted learner not heard yet), the lag is unknown (NaN, null in JSON).
// Thread-compatible. OnStatus is O(log n), Rows and ToJson O(n).
#ifndef DTD3_APP_MONITOR_TABLE_H_
#define DTD3_APP_MONITOR_TABLE_H_

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace dtd3::app {

// One status message as read from <ns>/status (idl/wire.idl Status).
struct ProcessStatus {
  std::string role;
  uint32_t id = 0;
  std::string host;
  uint32_t pid = 0;
  uint64_t incarnation = 0;
  uint64_t seq_no = 0;
  std::string json;  // the role's counters, one flat JSON object
};

class MonitorTable {
 public:
  using Clock = std::chrono::steady_clock;

  struct Row {
    ProcessStatus last;
    double age_s = 0;    // since the last status was heard
    bool lost = false;   // age_s > lost_after_periods * status_period_s
    double policy_lag = 0;  // actors only; NaN when unknown (see above)
  };

  // `status_period_s` > 0 (run.status_period_s), `lost_after_periods` >= 1.
  MonitorTable(double status_period_s, int lost_after_periods);

  void OnStatus(const ProcessStatus& status, Clock::time_point now);

  // Rows ordered by role (learner, replay, actor), then id, then host.
  std::vector<Row> Rows(Clock::time_point now) const;

  // One JSON object: {"status_period_s":..,"lost_after_periods":..,
  // "learner_weights_version":..|null,"max_policy_lag":..|null,"lost":N,
  // "processes":[{"role","id","host","pid","incarnation","seq_no","age_s",
  // "lost","policy_lag"(actors),"status":{the role's JSON}}]}.
  std::string ToJson(Clock::time_point now) const;

  bool empty() const { return rows_.empty(); }

 private:
  struct Seen {
    ProcessStatus status;
    Clock::time_point at;
  };
  using Key = std::tuple<int, uint32_t, std::string>;  // role rank, id, host
  const double status_period_s_;
  const int lost_after_periods_;
  std::map<Key, Seen> rows_;
};

// `s` as a JSON string literal, quotes included.
std::string JsonString(const std::string& s);

}  // namespace dtd3::app

#endif  // DTD3_APP_MONITOR_TABLE_H_
