#include "common/metrics/status_metrics.h"

#include <cctype>
#include <cstdlib>
#include <cstring>

namespace dtd3::metrics {
namespace {

// What the roles' status fields mean. `label` is set for a nested object:
// its keys become values of that label.
struct FieldSpec {
  const char* role;
  const char* key;
  const char* name;  // after dtd3_<role>_
  MetricType type;
  const char* help;
  const char* label = nullptr;
};

constexpr MetricType kC = MetricType::kCounter;
constexpr MetricType kG = MetricType::kGauge;

constexpr FieldSpec kSpecs[] = {
    // actor (actor/actor_service.cc)
    {"actor", "env_steps", "env_steps_total", kC, "Environment steps taken since start."},
    {"actor", "env_steps_per_s", "env_steps_per_second", kG, "Environment steps per second over the last status period."},
    {"actor", "episodes", "episodes_total", kC, "Episodes finished since start."},
    {"actor", "transitions_sent", "transitions_sent_total", kC, "Transitions written to the replay server."},
    {"actor", "transitions_unsent", "transitions_unsent_total", kC, "Transitions that could not be written in time."},
    {"actor", "episodes_unsent", "episodes_unsent_total", kC, "Episode reports that could not be written in time."},
    {"actor", "policy_incarnation", "policy_incarnation", kG, "Learner incarnation of the weights acting (0 = none yet)."},
    {"actor", "policy_version", "policy_version", kG, "Weights version acting, within its learner incarnation."},
    {"actor", "learner_step", "learner_step", kG, "Learner updates done when the acting weights were published."},
    {"actor", "weights_latency_ms", "weights_latency_milliseconds", kG, "Publish-to-apply latency of the last weights."},
    {"actor", "weights_applied", "weights_applied_total", kC, "Weights messages applied."},
    {"actor", "weights_rejected", "weights_rejected_total", kC, "Weights messages rejected (layout, size, value)."},
    {"actor", "weights_dropped", "weights_dropped_total", kC, "Weights messages dropped as not newer than the acting ones."},
    {"actor", "write_retries", "write_retries_total", kC, "Transition writes retried."},
    {"actor", "credit_wait_s", "credit_wait_seconds_total", kC, "Seconds spent waiting for replay insert credit."},
    {"actor", "credits_refused", "credits_refused_total", kC,
     "Insert credits ignored: from a second writer while the replay server's writer is live."},
    // replay (replay_server/replay_service.cc)
    {"replay", "size", "items", kG, "Items in the replay table."},
    {"replay", "inserts", "inserted_total", kC, "Transitions stored since start."},
    {"replay", "samples", "sampled_total", kC, "Items sampled since start."},
    {"replay", "evictions", "evicted_total", kC, "Items evicted since start."},
    {"replay", "inserts_per_s", "inserts_per_second", kG, "Transitions stored per second over the last status period."},
    {"replay", "samples_per_s", "samples_per_second", kG, "Items sampled per second over the last status period."},
    {"replay", "rejected", "rejected_batches_total", kC, "Transition batches rejected, all reasons."},
    {"replay", "rejected_by_reason", "rejected_total", kC, "Transition batches rejected, by reason.", "reason"},
    {"replay", "inserts_by_actor", "actor_inserted_total", kC, "Transitions stored, by actor id.", "actor"},
    {"replay", "gap_batches", "gap_batches_total", kC, "Transition batches missing in the senders' sequences."},
    {"replay", "duplicate_batches", "duplicate_batches_total", kC,
     "Transition batches dropped as already stored (a resend after a rematch) or numbered at or below the last one."},
    {"replay", "conflicting_batches", "conflicting_batches_total", kC,
     "Transition batches from a DDS writer other than the one owning the actor identity they claim."},
    {"replay", "senders", "senders", kG, "Actors sending transitions now."},
    {"replay", "senders_seen", "senders_seen_total", kC, "Actor incarnations that sent transitions since start."},
    {"replay", "priority_updates", "priority_updates_total", kC, "Priority updates applied."},
    {"replay", "stale_priority_updates", "stale_priority_updates_total", kC,
     "Priority updates for keys no longer in the table."},
    {"replay", "bad_priority_updates", "bad_priority_updates_total", kC, "Priority update messages rejected."},
    {"replay", "bad_requests", "bad_requests_total", kC, "Sample requests rejected."},
    {"replay", "foreign_requests", "foreign_requests_total", kC,
     "Sample requests ignored: from a second writer while the learner's writer is live."},
    {"replay", "foreign_priority_updates", "foreign_priority_updates_total", kC,
     "Priority updates ignored: from a second writer while the learner's writer is live."},
    {"replay", "unsent_batches", "unsent_batches_total", kC, "Sample batches that could not be sent in time."},
    {"replay", "beta", "is_beta", kG, "Importance-sampling exponent beta now."},
    // learner (learner/learner_service.cc)
    {"learner", "updates", "updates_total", kC, "Gradient updates done (continues across restarts)."},
    {"learner", "updates_per_s", "updates_per_second", kG, "Updates per second over the last status period."},
    {"learner", "busy_fraction", "busy_fraction", kG, "Fraction of the last status period spent updating."},
    {"learner", "samples_consumed", "samples_consumed_total", kC, "Sampled items trained on since start."},
    {"learner", "weights_incarnation", "weights_incarnation", kG, "This learner's incarnation (its weights' bundle)."},
    {"learner", "weights_version", "weights_version", kG, "Last weights version published in this incarnation."},
    {"learner", "episodes", "episodes_total", kC, "Episode reports received."},
    {"learner", "rejected_batches", "rejected_batches_total", kC, "Sample batches rejected."},
    {"learner", "rejected_episodes", "rejected_episodes_total", kC, "Episode reports rejected."},
    {"learner", "foreign_batches", "foreign_batches_total", kC,
     "Sample batches ignored: from a second writer while the replay server's writer is live."},
    {"learner", "duplicate_episodes", "duplicate_episodes_total", kC,
     "Episode reports re-sent by their writer (after a rematch), counted once."},
    {"learner", "expired_requests", "expired_requests_total", kC, "Sample requests re-issued after no answer."},
    {"learner", "unsent_priority_updates", "unsent_priority_updates_total", kC,
     "Priority updates that could not be sent in time."},
    {"learner", "critic_loss", "critic_loss", kG, "Critic loss of the last update."},
    {"learner", "actor_loss", "actor_loss", kG, "Actor loss of the last actor update."},
    {"learner", "mean_q", "mean_q", kG, "Mean Q value of the last sampled batch."},
    {"learner", "episode_return", "episode_return", kG, "Running mean episode return reported by the actors."},
    {"learner", "episode_cost", "episode_cost", kG, "Running mean episode cost reported by the actors."},
    {"learner", "success_rate", "success_rate", kG, "Running fraction of episodes reaching the goal."},
    {"learner", "collision_rate", "collision_rate", kG, "Running fraction of episodes ending in a collision."},
};

const FieldSpec* FindSpec(const std::string& role, const std::string& key) {
  for (const FieldSpec& s : kSpecs) {
    if (role == s.role && key == s.key) return &s;
  }
  return nullptr;
}

// Metric-name characters of a status key ("a.b-c" -> "a_b_c").
std::string Sanitize(const std::string& key) {
  std::string out;
  for (char c : key) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return out;
}

class Parser {
 public:
  explicit Parser(std::string_view s) : s_(s) {}

  bool Object(std::vector<JsonNumberField>* out, const std::string& parent, int depth) {
    if (!Eat('{')) return false;
    Space();
    if (Eat('}')) return true;
    while (true) {
      std::string key;
      if (!String(&key) || !Eat(':')) return false;
      Space();
      if (Peek() == '{') {
        if (depth > 0 || !Object(out, key, depth + 1)) return false;
      } else if (Peek() == '"') {
        std::string ignored;
        if (!String(&ignored)) return false;
      } else if (Word("null") || Word("true") || Word("false")) {
      } else {
        double v = 0;
        if (!Number(&v)) return false;
        out->push_back(depth == 0 ? JsonNumberField{key, "", v} : JsonNumberField{parent, key, v});
      }
      Space();
      if (Eat('}')) return true;
      if (!Eat(',')) return false;
    }
  }
  bool AtEnd() {
    Space();
    return i_ == s_.size();
  }

 private:
  char Peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void Space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool Eat(char c) {
    Space();
    if (Peek() != c) return false;
    ++i_;
    return true;
  }
  bool Word(const char* w) {
    const size_t n = std::strlen(w);
    if (s_.substr(i_, n) != w) return false;
    i_ += n;
    return true;
  }
  bool String(std::string* out) {
    if (!Eat('"')) return false;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        if (++i_ >= s_.size()) return false;
      }
      *out += s_[i_++];
    }
    return Eat('"');
  }
  bool Number(double* v) {
    const std::string text(s_.substr(i_, std::min<size_t>(64, s_.size() - i_)));
    char* end = nullptr;
    *v = std::strtod(text.c_str(), &end);
    if (end == text.c_str()) return false;
    i_ += static_cast<size_t>(end - text.c_str());
    return true;
  }

  std::string_view s_;
  size_t i_ = 0;
};

}  // namespace

bool ParseFlatJsonNumbers(std::string_view json, std::vector<JsonNumberField>* out) {
  out->clear();
  Parser p(json);
  return p.Object(out, "", 0) && p.AtEnd();
}

StatusMetrics::StatusMetrics(Registry* registry, std::string role, int id, const std::string& host,
                             uint64_t incarnation)
    : registry_(registry), role_(std::move(role)) {
  registry_->SetCommonLabels(
      {{"role", role_}, {"id", std::to_string(id)}, {"host", host}, {"incarnation", std::to_string(incarnation)}});
}

bool StatusMetrics::Update(std::string_view json) {
  std::vector<JsonNumberField> fields;
  if (!ParseFlatJsonNumbers(json, &fields)) return false;
  const std::string prefix = "dtd3_" + role_ + "_";
  for (const JsonNumberField& f : fields) {
    const FieldSpec* spec = FindSpec(role_, f.key);
    if (f.subkey.empty()) {
      if (spec != nullptr && spec->label == nullptr) {
        registry_->Set(prefix + spec->name, spec->type, spec->help, f.value);
      } else if (spec == nullptr) {
        registry_->Set(prefix + Sanitize(f.key), MetricType::kGauge, "Status field '" + f.key + "'.", f.value);
      }
    } else if (spec != nullptr && spec->label != nullptr) {
      registry_->Set(prefix + spec->name, spec->type, spec->help, f.value, {{spec->label, f.subkey}});
    }
  }
  return true;
}

}  // namespace dtd3::metrics
