#include "replay_server/table.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/util/check.h"
#include "replay_server/replay_config.h"
#include "replay_server/selectors/prioritized_selector.h"
#include "replay_server/selectors/uniform_selector.h"

namespace dtd3::replay {

namespace {

const ReplayConfig& CheckedConfig(const ReplayConfig& config, const TransitionShape& shape) {
  if (Status st = ValidateReplayConfig(config); !st.ok()) throw std::invalid_argument(st.message());
  if (shape.obs_dim <= 0 || shape.act_dim <= 0) {
    throw std::invalid_argument("table shape (obs_dim " + std::to_string(shape.obs_dim) + ", act_dim " +
                                std::to_string(shape.act_dim) + ") must have positive dims");
  }
  return config;
}

std::unique_ptr<ItemSelector> MakeSelector(const ReplayConfig& config) {
  if (config.sampler() == ReplayConfig::UNIFORM) return std::make_unique<UniformSelector>(config.capacity());
  return std::make_unique<PrioritizedSelector>(config.capacity(), config.alpha());
}

template <typename T>
void CopyRows(const T* src, int64_t src_row, T* dst, int64_t dst_row, int64_t rows, int64_t dim) {
  std::memcpy(dst + dst_row * dim, src + src_row * dim, sizeof(T) * rows * dim);
}

}  // namespace

SampleBuffers::SampleBuffers(int64_t batch_size, TransitionShape shape)
    : transitions(batch_size, shape), keys(batch_size), weights(batch_size), probabilities(batch_size) {}

SampleOutput SampleBuffers::Output() {
  return {transitions.MutableSpan(), keys.data(), weights.data(), probabilities.data()};
}

Table::Table(const ReplayConfig& config, TransitionShape shape, TableOptions options)
    : config_(CheckedConfig(config, shape)),
      shape_(shape),
      options_(options),
      capacity_(config.capacity()),
      limiter_(&mu_, RateLimiter::ParamsFromConfig(config)),
      selector_(MakeSelector(config)),
      rng_(config.seed()),
      obs_(capacity_ * shape.obs_dim),
      action_(capacity_ * shape.act_dim),
      reward_(capacity_),
      cost_(capacity_),
      next_obs_(capacity_ * shape.obs_dim),
      terminated_(capacity_),
      truncated_(capacity_),
      actor_id_(capacity_),
      policy_version_(capacity_),
      next_key_(options.first_key) {
  counters_.capacity = capacity_;
}

Table::~Table() { Close(); }

int64_t Table::SlotOf(Key key) const { return static_cast<int64_t>((key - options_.first_key) % capacity_); }

bool Table::IsLive(const Lock&, Key key) const {
  // Live keys are [next_key_ - size_, next_key_); unsigned arithmetic also
  // rejects keys above next_key_ (next_key_ - key wraps to a huge value).
  return key < next_key_ && next_key_ - key <= static_cast<Key>(size_);
}

double Table::Beta(const Lock&) const {
  const double start = config_.beta_start(), end = config_.beta_end();
  const int64_t anneal = config_.beta_anneal_samples();
  if (anneal <= 0 || counters_.samples >= anneal) return end;
  return start + (end - start) * (static_cast<double>(counters_.samples) / static_cast<double>(anneal));
}

void Table::CopyIn(const TransitionSpan& in, int64_t from, int64_t slot, int64_t count) {
  const int64_t od = shape_.obs_dim, ad = shape_.act_dim;
  CopyRows(in.obs, from, obs_.data(), slot, count, od);
  CopyRows(in.action, from, action_.data(), slot, count, ad);
  CopyRows(in.reward, from, reward_.data(), slot, count, 1);
  CopyRows(in.cost, from, cost_.data(), slot, count, 1);
  CopyRows(in.next_obs, from, next_obs_.data(), slot, count, od);
  CopyRows(in.terminated, from, terminated_.data(), slot, count, 1);
  CopyRows(in.truncated, from, truncated_.data(), slot, count, 1);
  CopyRows(in.actor_id, from, actor_id_.data(), slot, count, 1);
  CopyRows(in.policy_version, from, policy_version_.data(), slot, count, 1);
}

void Table::CopyOut(int64_t slot, const MutableTransitionSpan& out, int64_t i) const {
  const int64_t od = shape_.obs_dim, ad = shape_.act_dim;
  CopyRows(obs_.data(), slot, out.obs, i, 1, od);
  CopyRows(action_.data(), slot, out.action, i, 1, ad);
  out.reward[i] = reward_[slot];
  out.cost[i] = cost_[slot];
  CopyRows(next_obs_.data(), slot, out.next_obs, i, 1, od);
  out.terminated[i] = terminated_[slot];
  out.truncated[i] = truncated_[slot];
  out.actor_id[i] = actor_id_[slot];
  out.policy_version[i] = policy_version_[slot];
}

void Table::CountRejectedInserts(int64_t n) {
  Lock lock(mu_);
  counters_.rejected_inserts += std::max<int64_t>(n, 0);
}

Status Table::InsertBatch(const TransitionSpan& items, const double* priorities, std::chrono::nanoseconds timeout,
                          Key* keys_out) {
  const int64_t n = items.size;
  // Validate outside the lock: it reads only the caller's memory.
  Status st = ValidateTransitions(items, shape_);
  if (st.ok() && n > capacity_) {
    st = Status::InvalidArgument("transitions size (" + std::to_string(n) + ") must be <= replay.capacity (" +
                                 std::to_string(capacity_) + ")");
  }
  if (st.ok() && options_.rate_limit_inserts && config_.samples_per_insert() > 0.0) {
    const RateLimiter::Params& p = limiter_.params();
    if (static_cast<double>(n) * p.samples_per_insert > p.max_diff - p.min_diff) {
      st = Status::InvalidArgument("transitions size (" + std::to_string(n) +
                                   ") * replay.samples_per_insert must be <= 2 * replay.samples_per_insert_error_buffer"
                                   ", or the rate limiter could never admit the batch");
    }
  }
  for (int64_t i = 0; st.ok() && priorities != nullptr && i < n; ++i) {
    if (!std::isfinite(priorities[i]) || priorities[i] < 0.0) {
      std::ostringstream os;
      os << "priorities[" << i << "] (" << priorities[i] << ") must be finite and >= 0";
      st = Status::InvalidArgument(os.str());
    }
  }
  if (!st.ok()) {
    CountRejectedInserts(n);
    return st;
  }
  if (n == 0) return Status::Ok();

  Lock lock(mu_);
  if (closed_) return Status::Cancelled("table closed");
  if (options_.rate_limit_inserts) {
    if (Status wait = limiter_.AwaitCanInsert(lock, n, timeout); !wait.ok()) return wait;
  }

  // Items of one batch share the max priority from before the batch.
  const double default_priority = priorities ? 0.0 : selector_->MaxPriority();
  int64_t evicted = 0;
  for (int64_t done = 0; done < n;) {
    const int64_t run = std::min(n - done, capacity_ - head_);  // up to the ring's end
    CopyIn(items, done, head_, run);
    for (int64_t i = 0; i < run; ++i) {
      const int64_t slot = head_ + i;
      const double priority = priorities ? priorities[done + i] : default_priority;
      if (size_ == capacity_) {
        // FIFO: the oldest item sits at the write slot. Selectors know items
        // by slot, so replacing it is an Update (one tree walk, not two).
        selector_->Update(slot, priority);
        ++evicted;
      } else {
        selector_->Insert(slot, priority);
        ++size_;
      }
      if (keys_out) keys_out[done + i] = next_key_;
      ++next_key_;
    }
    done += run;
    head_ = (head_ + run) % capacity_;
  }
  counters_.inserts += n;
  counters_.evictions += evicted;
  limiter_.RecordInserts(lock, n);
  if (evicted > 0) limiter_.RecordDeletes(lock, evicted);
  return Status::Ok();
}

Status Table::SampleBatch(int64_t batch_size, std::chrono::nanoseconds timeout, const SampleOutput& out) {
  if (batch_size <= 0) {
    return Status::InvalidArgument("batch_size (" + std::to_string(batch_size) + ") must be > 0");
  }
  if (Status st = ValidateOutput(out.transitions, shape_); !st.ok()) return st;
  if (out.transitions.size < batch_size || out.keys == nullptr || out.weights == nullptr) {
    return Status::InvalidArgument("output for batch_size (" + std::to_string(batch_size) +
                                   ") needs transitions, keys and weights of that size (transitions size " +
                                   std::to_string(out.transitions.size) + ")");
  }
  {
    const RateLimiter::Params& p = limiter_.params();
    if (static_cast<double>(batch_size) > p.max_diff - p.min_diff) {
      return Status::InvalidArgument("batch_size (" + std::to_string(batch_size) +
                                     ") must be <= 2 * replay.samples_per_insert_error_buffer, or the rate limiter "
                                     "could never admit it");
    }
  }

  Lock lock(mu_);
  if (Status wait = limiter_.AwaitCanSample(lock, batch_size, timeout); !wait.ok()) return wait;
  if (closed_) return Status::Cancelled("table closed");
  DTD3_CHECK(size_ > 0 && selector_->Size() == size_) << "size " << size_ << " selector " << selector_->Size();

  const double beta = Beta(lock);
  const double n_items = static_cast<double>(size_);
  const Key oldest_key = next_key_ - static_cast<Key>(size_);
  const int64_t oldest_slot = SlotOf(oldest_key);
  if (static_cast<int64_t>(weight_scratch_.size()) < batch_size) weight_scratch_.resize(batch_size);
  double max_weight = 0.0;
  for (int64_t i = 0; i < batch_size; ++i) {
    const ItemSelector::Selection s = selector_->Sample(rng_);
    const int64_t age = (s.slot - oldest_slot + capacity_) % capacity_;  // 0 = oldest
    out.keys[i] = oldest_key + static_cast<Key>(age);
    if (out.probabilities) out.probabilities[i] = s.probability;
    const double w = beta == 0.0 ? 1.0 : std::pow(n_items * s.probability, -beta);
    weight_scratch_[i] = w;
    max_weight = std::max(max_weight, w);
    CopyOut(s.slot, out.transitions, i);
  }
  for (int64_t i = 0; i < batch_size; ++i) out.weights[i] = static_cast<float>(weight_scratch_[i] / max_weight);
  counters_.samples += batch_size;
  limiter_.RecordSamples(lock, batch_size);
  return Status::Ok();
}

Status Table::UpdatePriorities(const Key* keys, const double* td_errors, int64_t n, int64_t* num_stale_out) {
  if (num_stale_out) *num_stale_out = 0;
  Status st;
  if (n < 0) st = Status::InvalidArgument("priority update size (" + std::to_string(n) + ") must be >= 0");
  if (st.ok() && n > 0 && (keys == nullptr || td_errors == nullptr)) {
    st = Status::InvalidArgument("priority update: keys and td_errors must be non-null");
  }
  for (int64_t i = 0; st.ok() && i < n; ++i) {
    if (!std::isfinite(td_errors[i])) {
      std::ostringstream os;
      os << "td_errors[" << i << "] (" << td_errors[i] << ") must be finite";
      st = Status::InvalidArgument(os.str());
    }
  }
  Lock lock(mu_);
  if (!st.ok()) {
    counters_.rejected_priority_updates += std::max<int64_t>(n, 0);
    return st;
  }
  if (closed_) return Status::Cancelled("table closed");
  int64_t stale = 0;
  for (int64_t i = 0; i < n; ++i) {
    if (!IsLive(lock, keys[i])) {
      ++stale;
      continue;
    }
    selector_->Update(SlotOf(keys[i]), std::fabs(td_errors[i]) + config_.priority_eps());
  }
  counters_.priority_updates += n - stale;
  counters_.stale_priority_updates += stale;
  if (num_stale_out) *num_stale_out = stale;
  return Status::Ok();
}

void Table::Close() {
  Lock lock(mu_);
  closed_ = true;
  limiter_.Cancel(lock);
}

TableStats Table::Stats() const {
  Lock lock(mu_);
  TableStats s = counters_;
  s.size = size_;
  s.beta = Beta(lock);
  s.max_priority = selector_->MaxPriority();
  s.rate_limiter_diff = limiter_.Diff(lock);
  s.insert_headroom = limiter_.InsertHeadroom(lock);
  s.next_key = next_key_;
  s.closed = closed_;
  return s;
}

bool Table::Contains(Key key) const {
  Lock lock(mu_);
  return IsLive(lock, key);
}

double Table::Probability(Key key) const {
  Lock lock(mu_);
  return IsLive(lock, key) ? selector_->Probability(SlotOf(key)) : 0.0;
}

}  // namespace dtd3::replay
