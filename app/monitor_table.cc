#include "app/monitor_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/util/check.h"
#include "common/util/json_fields.h"

namespace dtd3::app {
namespace {

int RoleRank(const std::string& role) {
  if (role == "learner") return 0;
  if (role == "replay") return 1;
  if (role == "actor") return 2;
  return 3;
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", v);  // 0.2, not 0.20000000000000001
  return buf;
}

// A role's status JSON embedded as is when it looks like an object on one
// line (surrounding blanks dropped), else null: the status comes from the
// network, and `--json` prints one object per line.
std::string Embedded(const std::string& json) {
  const auto first = json.find_first_not_of(" \t\r\n");
  const auto last = json.find_last_not_of(" \t\r\n");
  if (first == std::string::npos || json[first] != '{' || json[last] != '}') return "null";
  const std::string object = json.substr(first, last - first + 1);
  if (object.find_first_of("\r\n") != std::string::npos) return "null";
  return object;
}

}  // namespace

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

MonitorTable::MonitorTable(double status_period_s, int lost_after_periods)
    : status_period_s_(status_period_s), lost_after_periods_(lost_after_periods) {
  DTD3_CHECK(status_period_s > 0) << status_period_s;
  DTD3_CHECK(lost_after_periods >= 1) << lost_after_periods;
}

void MonitorTable::OnStatus(const ProcessStatus& status, Clock::time_point now) {
  rows_[Key{RoleRank(status.role), status.id, status.host}] = Seen{status, now};
}

std::vector<MonitorTable::Row> MonitorTable::Rows(Clock::time_point now) const {
  // The freshest learner's bundle version (incarnation, version).
  bool have_learner = false;
  double learner_incarnation = 0, learner_version = 0;
  Clock::time_point learner_at{};
  for (const auto& [key, seen] : rows_) {
    if (seen.status.role != "learner" || (have_learner && seen.at < learner_at)) continue;
    have_learner = true;
    learner_at = seen.at;
    learner_incarnation = util::JsonNumber(seen.status.json, "weights_incarnation", 0);
    learner_version = util::JsonNumber(seen.status.json, "weights_version", 0);
  }
  std::vector<Row> rows;
  for (const auto& [key, seen] : rows_) {
    Row r;
    r.last = seen.status;
    r.age_s = std::chrono::duration<double>(now - seen.at).count();
    r.lost = r.age_s > lost_after_periods_ * status_period_s_;
    r.policy_lag = std::numeric_limits<double>::quiet_NaN();
    if (seen.status.role == "actor" && have_learner) {
      const double inc = util::JsonNumber(seen.status.json, "policy_incarnation", 0);
      const double version = util::JsonNumber(seen.status.json, "policy_version", 0);
      if (inc == learner_incarnation) {
        // The two statuses are taken at different moments: an actor may
        // already run weights newer than the learner's last status names.
        r.policy_lag = std::max(0.0, learner_version - version);
      } else if (inc < learner_incarnation) {
        r.policy_lag = learner_version;
      }
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string MonitorTable::ToJson(Clock::time_point now) const {
  const std::vector<Row> rows = Rows(now);
  double weights_version = std::numeric_limits<double>::quiet_NaN();
  double max_lag = std::numeric_limits<double>::quiet_NaN();
  int lost = 0;
  std::string processes;
  for (const Row& r : rows) {
    const ProcessStatus& s = r.last;
    if (s.role == "learner" && std::isnan(weights_version)) {
      weights_version = util::JsonNumber(s.json, "weights_version", 0);
    }
    if (s.role == "actor" && !r.lost && std::isfinite(r.policy_lag)) {
      max_lag = std::isnan(max_lag) ? r.policy_lag : std::max(max_lag, r.policy_lag);
    }
    lost += r.lost ? 1 : 0;
    char age[32];
    std::snprintf(age, sizeof age, "%.3f", r.age_s);
    processes += std::string(processes.empty() ? "" : ",") + "{\"role\":" + JsonString(s.role) +
                 ",\"id\":" + std::to_string(s.id) + ",\"host\":" + JsonString(s.host) +
                 ",\"pid\":" + std::to_string(s.pid) + ",\"incarnation\":" + std::to_string(s.incarnation) +
                 ",\"seq_no\":" + std::to_string(s.seq_no) + ",\"age_s\":" + age +
                 ",\"lost\":" + (r.lost ? "true" : "false") +
                 (s.role == "actor" ? ",\"policy_lag\":" + Number(r.policy_lag) : std::string()) +
                 ",\"status\":" + Embedded(s.json) + "}";
  }
  return "{\"status_period_s\":" + Number(status_period_s_) +
         ",\"lost_after_periods\":" + std::to_string(lost_after_periods_) +
         ",\"learner_weights_version\":" + Number(weights_version) + ",\"max_policy_lag\":" + Number(max_lag) +
         ",\"lost\":" + std::to_string(lost) + ",\"processes\":[" + processes + "]}";
}

}  // namespace dtd3::app
