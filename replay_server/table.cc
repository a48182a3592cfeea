#include "replay_server/table.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <utility>

#include "common/util/check.h"

namespace dtd3::replay {

namespace {

// The parts come from a validated configuration (replay_config.h's
// TablePartsFrom) or a test: a bad one is a bug.
const TableParts& CheckedParts(const TableParts& parts, const TransitionShape& shape) {
  DTD3_CHECK(shape.obs_dim > 0 && shape.act_dim > 0)
      << "table shape (obs_dim " << shape.obs_dim << ", act_dim " << shape.act_dim << ") must have positive dims";
  DTD3_CHECK(parts.capacity >= 1 && parts.capacity < (int64_t{1} << 31)) << "capacity " << parts.capacity;
  DTD3_CHECK(parts.selector != nullptr && parts.selector->Size() == 0) << "a table needs an empty selector";
  const SamplingSettings& s = parts.sampling;
  DTD3_CHECK(s.beta_start >= 0.0 && s.beta_start <= 1.0 && s.beta_end >= 0.0 && s.beta_end <= 1.0)
      << "beta_start " << s.beta_start << " beta_end " << s.beta_end;
  DTD3_CHECK(s.beta_anneal_samples >= 0) << "beta_anneal_samples " << s.beta_anneal_samples;
  DTD3_CHECK(std::isfinite(s.priority_eps) && s.priority_eps > 0.0) << "priority_eps " << s.priority_eps;
  return parts;
}

// How far ahead of its writes a filling ring is mapped in, all columns
// together: a chunk costs ~2 ms to map in and is at most this much
// resident memory before it holds items.
constexpr int64_t kPrefaultBytes = int64_t{32} << 20;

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

Table::Table(TableParts parts, TransitionShape shape, TableOptions options)
    : sampling_(CheckedParts(parts, shape).sampling),
      shape_(shape),
      options_(options),
      capacity_(parts.capacity),
      prioritized_(parts.selector->prioritized()),
      alpha_(parts.selector->alpha()),
      limiter_(&mu_, parts.limiter),
      selector_(std::move(parts.selector)),
      rng_(parts.sampling.seed),
// The line after the macro would be indented further.
// clang-format off
#define DTD3_X(name, type, width) name##_(capacity_ * shape.Width(dds::FieldWidth::width)),
      DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
      key_base_(options.first_key),
      // clang-format on
      next_key_(options.first_key) {
  counters_.capacity = capacity_;
}

Table::~Table() { Close(); }

int64_t Table::SlotOf(Key key) const { return static_cast<int64_t>((key - key_base_) % capacity_); }

bool Table::IsLive(const Lock&, Key key) const {
  // Live keys are [next_key_ - size_, next_key_); unsigned arithmetic also
  // rejects keys above next_key_ (next_key_ - key wraps to a huge value).
  return key < next_key_ && next_key_ - key <= static_cast<Key>(size_);
}

double Table::Beta(const Lock&) const {
  const double start = sampling_.beta_start, end = sampling_.beta_end;
  const int64_t anneal = sampling_.beta_anneal_samples;
  if (anneal <= 0 || counters_.samples >= anneal) return end;
  return start + (end - start) * (static_cast<double>(counters_.samples) / static_cast<double>(anneal));
}

bool Table::PrefaultSlots(int64_t end) {
  bool ok = true;
#define DTD3_X(name, type, width)                                                         \
  ok = PrefaultZeroed(name##_, prefaulted_slots_ * shape_.Width(dds::FieldWidth::width),  \
                      static_cast<size_t>(end) * shape_.Width(dds::FieldWidth::width)) && \
       ok;
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
  prefaulted_slots_ = end;  // a range the kernel refused faults in as it is written
  return ok;
}

Status Table::MapInRing() {
  Lock lock(mu_);
  if (!PrefaultSlots(capacity_)) {
    return Status::ResourceExhausted("cannot map in the replay table's " + std::to_string(RingBytes() >> 20) +
                                     " MB ring (replay.capacity " + std::to_string(capacity_) +
                                     "): lower replay.capacity, or set replay.prefault=false to take memory as it "
                                     "fills");
  }
  return Status::Ok();
}

void Table::CopyIn(const TransitionSpan& in, int64_t from, int64_t slot, int64_t count) {
  if (slot + count > prefaulted_slots_) {
    // Map in the next chunk of every column at once (zeroed_allocator.h).
    const int64_t ahead = std::max<int64_t>(1, kPrefaultBytes / shape_.BytesPerTransition());
    PrefaultSlots(std::min(capacity_, slot + count + ahead));
  }
#define DTD3_X(name, type, width) \
  CopyRows(in.name, from, name##_.data(), slot, count, shape_.Width(dds::FieldWidth::width));
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
}

void Table::CopyOut(int64_t slot, const MutableTransitionSpan& out, int64_t i) const {
  CopyOutRows(slot, out, i, 1);
}

void Table::CopyOutRows(int64_t slot, const MutableTransitionSpan& out, int64_t i, int64_t rows) const {
#define DTD3_X(name, type, width) \
  CopyRows(name##_.data(), slot, out.name, i, rows, shape_.Width(dds::FieldWidth::width));
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
}

void Table::CountRejectedInserts(int64_t n) {
  Lock lock(mu_);
  counters_.rejected_inserts += std::max<int64_t>(n, 0);
}

Status Table::InsertBatch(const TransitionSpan& items, const double* priorities, std::chrono::nanoseconds timeout,
                          Key* keys_out, const std::function<void()>& on_stored) {
  const int64_t n = items.size;
  // Validate outside the lock: it reads only the caller's memory.
  Status st = ValidateTransitions(items, shape_);
  if (st.ok() && n > capacity_) {
    st = Status::InvalidArgument("transitions size (" + std::to_string(n) + ") must be <= replay.capacity (" +
                                 std::to_string(capacity_) + ")");
  }
  if (st.ok() && options_.rate_limit_inserts && limiter_.params().samples_per_insert > 0.0) {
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
    if (export_) PreserveForExport(lock, head_, run);
    CopyIn(items, done, head_, run);
    // A run is all new slots (the ring is filling: head_ == size_) or all
    // present ones (full: the oldest item sits at the write slot, and
    // replacing it is an Update, since selectors know items by slot).
    const bool full = size_ == capacity_;
    DTD3_CHECK(full || head_ == size_) << "head " << head_ << " size " << size_;
    selector_->PutRun(head_, run, priorities ? priorities + done : nullptr, default_priority, full);
    if (full) {
      evicted += run;
    } else {
      size_ += run;
    }
    for (int64_t i = 0; i < run; ++i) {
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
  if (on_stored) on_stored();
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
    const int64_t slot = SlotOf(keys[i]);
    if (export_) PreserveForExport(lock, slot, 1);
    selector_->Update(slot, std::fabs(td_errors[i]) + sampling_.priority_eps);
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

void Table::PreserveForExport(const Lock&, int64_t begin, int64_t count) {
  const int64_t end = std::min(begin + count, export_size_);
  const MutableTransitionSpan to = export_->items.MutableSpan();
  for (int64_t slot = begin; slot < end; ++slot) {
    if (export_copied_[slot]) continue;
    CopyOut(slot, to, slot);
    if (prioritized_) export_->priorities[slot] = selector_->Priority(slot);
    export_copied_[slot] = 1;
    ++export_copied_by_writers_;
  }
}

ExportStats Table::Export(TableState* out, const std::function<void()>& at_capture, int64_t chunk_slots,
                          const std::function<void()>& between_chunks) {
  DTD3_CHECK(out != nullptr && chunk_slots > 0) << "chunk_slots " << chunk_slots;
  const auto t_start = std::chrono::steady_clock::now();
  ExportStats stats;
  auto hold = [&stats](std::chrono::steady_clock::time_point t0) {
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    stats.longest_hold_ms = std::max(stats.longest_hold_ms, ms);
    stats.total_hold_ms += ms;
    ++stats.lock_holds;
  };
  const bool prioritized = prioritized_;

  // 1. The instant. Buffers are allocated outside the lock for the size seen
  // before it, with slack; the size only grows, so retry if it outgrew them.
  std::vector<uint8_t> copied;
  int64_t size = 0;
  for (;;) {
    int64_t seen;
    {
      Lock lock(mu_);
      seen = size_;
    }
    const int64_t rows = std::min(capacity_, seen + seen / 8 + 4096);
    if (out->items.size() < rows || !(out->items.shape() == shape_)) out->items = TransitionBatch(rows, shape_);
    copied.assign(rows, 0);
    out->priorities.assign(prioritized ? rows : 0, 0.0);
    Lock lock(mu_);
    const auto t0 = std::chrono::steady_clock::now();
    if (size_ > rows) continue;
    DTD3_CHECK(export_ == nullptr) << "one Export at a time";
    size = size_;
    out->shape = shape_;
    out->capacity = capacity_;
    out->prioritized = prioritized_;
    out->alpha = alpha_;
    out->key_base = key_base_;
    out->next_key = next_key_;
    out->head = head_;
    out->size = size_;
    std::ostringstream rng;
    rng << rng_;
    out->rng_state = rng.str();
    out->counters = counters_;
    out->limiter = limiter_.counters(lock);
    if (at_capture) at_capture();
    export_ = out;
    export_size_ = size;
    export_copied_ = std::move(copied);
    export_copied_by_writers_ = 0;
    out->priorities.resize(prioritized ? size : 0);  // shrinks in place: no allocation under the lock
    hold(t0);
    break;
  }

  // 2. The ring, chunk by chunk; slots a writer already preserved are skipped.
  const MutableTransitionSpan to = out->items.MutableSpan();
  for (int64_t begin = 0; begin < size; begin += chunk_slots) {
    if (begin > 0 && between_chunks) between_chunks();
    const int64_t end = std::min(size, begin + chunk_slots);
    Lock lock(mu_);
    const auto t0 = std::chrono::steady_clock::now();
    for (int64_t s = begin; s < end;) {
      if (export_copied_[s]) {
        ++s;
        continue;
      }
      int64_t e = s;
      while (e < end && !export_copied_[e]) ++e;
      const int64_t n = e - s;
      CopyOutRows(s, to, s, n);
      if (prioritized) {
        for (int64_t k = s; k < e; ++k) out->priorities[k] = selector_->Priority(k);
      }
      std::fill(export_copied_.begin() + s, export_copied_.begin() + e, 1);
      s = e;
    }
    hold(t0);
  }

  Lock lock(mu_);
  stats.copied_by_writers = export_copied_by_writers_;
  export_ = nullptr;
  export_size_ = 0;
  std::vector<uint8_t>().swap(export_copied_);  // freed, not kept
  stats.items = size;
  stats.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return stats;
}

Status Table::Restore(const TableState& st) {
  auto mismatch = [](const std::string& what, const std::string& have, const std::string& want) {
    return Status::FailedPrecondition("snapshot " + what + " (" + have + ") != this table's (" + want + ")");
  };
  if (!(st.shape == shape_)) {
    return mismatch("shape", std::to_string(st.shape.obs_dim) + ", " + std::to_string(st.shape.act_dim),
                    std::to_string(shape_.obs_dim) + ", " + std::to_string(shape_.act_dim));
  }
  if (st.capacity != capacity_) return mismatch("capacity", std::to_string(st.capacity), std::to_string(capacity_));
  auto kind = [](bool prioritized) { return prioritized ? "prioritized" : "uniform"; };
  if (st.prioritized != prioritized_) return mismatch("selector", kind(st.prioritized), kind(prioritized_));
  const bool prioritized = prioritized_;
  if (prioritized && st.alpha != alpha_) {
    std::ostringstream have, want;
    have.precision(17);
    want.precision(17);
    have << st.alpha;
    want << alpha_;
    return mismatch("alpha", have.str(), want.str());
  }
  // Consistency of the state itself.
  auto invalid = [](const std::string& m) { return Status::InvalidArgument("snapshot state: " + m); };
  const int64_t n = st.size;
  if (n < 0 || n > capacity_) return invalid("size " + std::to_string(n) + " not in [0, capacity]");
  if (st.items.size() < n) return invalid("items hold " + std::to_string(st.items.size()) + " rows < size");
  if (prioritized && static_cast<int64_t>(st.priorities.size()) != n) {
    return invalid(std::to_string(st.priorities.size()) + " priorities for size " + std::to_string(n));
  }
  if (st.head < 0 || st.head >= capacity_ || (n < capacity_ && st.head != n)) {
    return invalid("head " + std::to_string(st.head) + " with size " + std::to_string(n));
  }
  const Key issued = st.next_key - st.key_base;
  if (st.next_key < st.key_base || issued < static_cast<Key>(n) ||
      static_cast<int64_t>(issued % static_cast<Key>(capacity_)) != st.head) {
    return invalid("next_key " + std::to_string(st.next_key) + " does not match key_base " +
                   std::to_string(st.key_base) + ", head and size");
  }
  const TableStats& c = st.counters;
  if (c.inserts < n || c.inserts - c.evictions != n || c.samples < 0 || c.priority_updates < 0 ||
      c.stale_priority_updates < 0 || c.rejected_inserts < 0 || c.rejected_priority_updates < 0) {
    return invalid("counters (inserts " + std::to_string(c.inserts) + ", evictions " + std::to_string(c.evictions) +
                   ") do not match size " + std::to_string(n));
  }
  const RateLimiter::Counters& l = st.limiter;
  if (l.inserts < 0 || l.samples < 0 || l.deletes < 0 || l.inserts - l.deletes != n) {
    return invalid("rate limiter counters (inserts " + std::to_string(l.inserts) + ", deletes " +
                   std::to_string(l.deletes) + ") do not match size " + std::to_string(n));
  }
  TransitionSpan span = st.items.Span();
  span.size = n;
  if (Status v = ValidateTransitions(span, shape_); !v.ok()) return invalid(v.message());
  for (int64_t i = 0; prioritized && i < n; ++i) {
    if (!std::isfinite(st.priorities[i]) || st.priorities[i] < 0.0) {
      std::ostringstream os;
      os << "priorities[" << i << "] (" << st.priorities[i] << ") must be finite and >= 0";
      return invalid(os.str());
    }
  }
  Rng rng;
  {
    std::istringstream is(st.rng_state);
    is >> rng;
    if (is.fail()) return invalid("rng_state is not a std::mt19937_64 state");
  }

  Lock lock(mu_);
  if (closed_ || size_ != 0 || counters_.inserts != 0 || export_ != nullptr) {
    return Status::FailedPrecondition("restore into a table that is closed or already used");
  }
  if (n > 0) CopyIn(span, 0, 0, n);
  // Present slots 0 .. n-1 inserted in slot order: the order the table
  // itself inserts them, so the selector's internal order (uniform draws)
  // and its sum tree (a function of the leaves) come out identical.
  for (int64_t slot = 0; slot < n; ++slot) selector_->Insert(slot, prioritized ? st.priorities[slot] : 1.0);
  key_base_ = st.key_base;
  next_key_ = st.next_key;
  head_ = st.head;
  size_ = n;
  rng_ = rng;
  counters_.inserts = c.inserts;
  counters_.samples = c.samples;
  counters_.evictions = c.evictions;
  counters_.priority_updates = c.priority_updates;
  counters_.stale_priority_updates = c.stale_priority_updates;
  counters_.rejected_inserts = c.rejected_inserts;
  counters_.rejected_priority_updates = c.rejected_priority_updates;
  limiter_.RestoreCounters(lock, l);
  return Status::Ok();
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
