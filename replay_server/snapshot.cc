#include "replay_server/snapshot.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "idl/snapshot.pb.h"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "replay snapshots are little endian");

namespace dtd3::replay {

namespace {

constexpr char kMagic[8] = {'D', 'T', 'D', '3', 'R', 'S', 'N', 'P'};
constexpr uint32_t kMaxHeaderBytes = 64u << 20;  // a header with 1M senders is ~30 MB
constexpr size_t kIoChunk = size_t{8} << 20;

// One raw column: `rows * per_row` elements of `elem` bytes at `data`.
struct Column {
  const char* name;
  void* data;
  size_t elem;
  int64_t per_row;
};

// The columns of a state, in file order. Mutable access for reading into:
// the stored fields in list order (DTD3_TRANSITION_STORED_FIELDS), then the
// priorities of a prioritised table.
std::vector<Column> Columns(TableState& t) {
  TransitionBatch& b = t.items;
  std::vector<Column> c = {
#define DTD3_X(name, type, width) {#name, b.name.data(), sizeof(type), t.shape.Width(dds::FieldWidth::width)},
      DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
  };
  if (t.prioritized) c.push_back({"priority", t.priorities.data(), sizeof(double), 1});
  return c;
}

uint32_t Crc32(const void* data, uint64_t bytes, uint32_t crc = 0) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  while (bytes > 0) {
    const uInt n = static_cast<uInt>(std::min<uint64_t>(bytes, 1u << 30));
    c = crc32(c, p, n);
    p += n;
    bytes -= n;
  }
  return static_cast<uint32_t>(c);
}

// Whether a block's stored checksum is the one computed. A fuzzing build
// (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION, set by -DDTD3_FUZZ=ON only)
// accepts any, so fuzz_snapshot reaches the checks behind the checksums:
// a crafted file can carry correct checksums, so those checks must hold on
// their own.
bool ChecksumMatches(uint32_t computed, uint32_t stored) {
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  (void)computed;
  (void)stored;
  return true;
#else
  return computed == stored;
#endif
}

Status Errno(const std::string& what, const std::string& path) {
  return Status::Internal(what + " " + path + ": " + std::strerror(errno));
}

// Closes the descriptor on every path.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

Status WriteAll(int fd, const void* data, uint64_t bytes, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, std::min<uint64_t>(bytes, kIoChunk));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Errno("write", path);
    p += n;
    bytes -= static_cast<uint64_t>(n);
  }
  return Status::Ok();
}

// Reads exactly `bytes`; *got says how many arrived before the end of file.
Status ReadAll(int fd, void* data, uint64_t bytes, const std::string& path, uint64_t* got) {
  char* p = static_cast<char*>(data);
  *got = 0;
  while (*got < bytes) {
    const ssize_t n = ::read(fd, p + *got, std::min<uint64_t>(bytes - *got, kIoChunk));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Errno("read", path);
    if (n == 0) break;
    *got += static_cast<uint64_t>(n);
  }
  return Status::Ok();
}

template <typename A, typename B>
Status Mismatch(const std::string& field, const A& have, const B& want) {
  std::ostringstream os;
  os.precision(17);
  os << "snapshot " << field << " (" << have << ") != this server's (" << want << ")";
  return Status::FailedPrecondition(os.str());
}

}  // namespace

Status WriteSnapshot(const std::string& dir, const SnapshotContents& contents, SnapshotWriteStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::Internal("create directory " + dir + ": " + ec.message());
  const std::string path = (std::filesystem::path(dir) / kSnapshotFileName).string();
  const std::string tmp = path + ".tmp";

  const TableState& t = contents.table;
  snapshot::ReplaySnapshotHeader h;
  h.set_format_version(kSnapshotFormatVersion);
  h.set_created_unix_ns(contents.created_unix_ns);
  h.set_layout_hash(contents.layout_hash);
  h.set_obs_dim(t.shape.obs_dim);
  h.set_act_dim(t.shape.act_dim);
  h.set_capacity(t.capacity);
  h.set_sampler(SamplerOf(t.prioritized));
  h.set_alpha(t.alpha);
  h.set_key_base(t.key_base);
  h.set_next_key(t.next_key);
  h.set_head(t.head);
  h.set_size(t.size);
  h.set_rng_state(t.rng_state);
  h.set_inserts(t.counters.inserts);
  h.set_samples(t.counters.samples);
  h.set_evictions(t.counters.evictions);
  h.set_priority_updates(t.counters.priority_updates);
  h.set_stale_priority_updates(t.counters.stale_priority_updates);
  h.set_rejected_inserts(t.counters.rejected_inserts);
  h.set_rejected_priority_updates(t.counters.rejected_priority_updates);
  h.set_limiter_inserts(t.limiter.inserts);
  h.set_limiter_samples(t.limiter.samples);
  h.set_limiter_deletes(t.limiter.deletes);
  for (const SequenceTracker::SenderState& s : contents.senders) {
    snapshot::SenderSequence* m = h.add_senders();
    m->set_actor_id(s.actor_id);
    m->set_incarnation(s.incarnation);
    m->set_last_seq_no(s.last_seq_no);
  }
  h.set_sequence_gaps(contents.sequence_gaps);
  // Columns() needs mutable access only to hand out pointers; nothing is written.
  const std::vector<Column> columns = Columns(const_cast<TableState&>(t));
  uint64_t total = 0;
  for (const Column& c : columns) {
    const uint64_t bytes = static_cast<uint64_t>(t.size) * c.per_row * c.elem;
    snapshot::ColumnBlock* b = h.add_blocks();
    b->set_name(c.name);
    b->set_bytes(bytes);
    b->set_crc32(Crc32(c.data, bytes));
    total += bytes;
  }
  std::string header;
  if (!h.SerializeToString(&header) || header.size() > kMaxHeaderBytes) {
    return Status::Internal("snapshot header of " + std::to_string(header.size()) + " bytes cannot be written");
  }
  const uint32_t header_size = static_cast<uint32_t>(header.size());
  const uint32_t header_crc = Crc32(header.data(), header.size());

  {
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (fd.get() < 0) return Errno("open", tmp);
    for (Status st : {WriteAll(fd.get(), kMagic, sizeof kMagic, tmp),
                      WriteAll(fd.get(), &header_size, sizeof header_size, tmp),
                      WriteAll(fd.get(), header.data(), header.size(), tmp),
                      WriteAll(fd.get(), &header_crc, sizeof header_crc, tmp)}) {
      if (!st.ok()) return st;
    }
    for (const Column& c : columns) {
      const uint64_t bytes = static_cast<uint64_t>(t.size) * c.per_row * c.elem;
      if (Status st = WriteAll(fd.get(), c.data, bytes, tmp); !st.ok()) return st;
    }
    if (::fsync(fd.get()) != 0) return Errno("fsync", tmp);
    if (::close(fd.release()) != 0) return Errno("close", tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) return Errno("rename to " + path + " of", tmp);
  {
    // The rename is durable only once the directory is.
    Fd d(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (d.get() < 0) return Errno("open directory", dir);
    if (::fsync(d.get()) != 0) return Errno("fsync directory", dir);
  }
  if (stats) {
    stats->bytes = static_cast<int64_t>(sizeof kMagic + 2 * sizeof(uint32_t) + header.size() + total);
    stats->write_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return Status::Ok();
}

Status ReadSnapshot(const std::string& dir, const SnapshotExpectation& expect, SnapshotContents* out) {
  const std::string path = (std::filesystem::path(dir) / kSnapshotFileName).string();
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    if (errno == ENOENT) return Status::NotFound("no snapshot at " + path);
    return Errno("open", path);
  }
  struct stat st;
  if (::fstat(fd.get(), &st) != 0) return Errno("stat", path);
  const uint64_t file_bytes = static_cast<uint64_t>(st.st_size);
  auto truncated = [&](const std::string& what) {
    return Status::DataLoss(path + " is truncated: it ends inside " + what + " (file " + std::to_string(file_bytes) +
                            " bytes)");
  };

  char magic[sizeof kMagic];
  uint32_t header_size = 0, header_crc = 0;
  uint64_t got = 0;
  if (Status s = ReadAll(fd.get(), magic, sizeof magic, path, &got); !s.ok()) return s;
  if (got < sizeof magic) return truncated("the magic");
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) return Status::DataLoss(path + " is not a replay snapshot");
  if (Status s = ReadAll(fd.get(), &header_size, sizeof header_size, path, &got); !s.ok()) return s;
  if (got < sizeof header_size) return truncated("the header size");
  if (header_size > kMaxHeaderBytes) {
    return Status::DataLoss(path + ": header size " + std::to_string(header_size) + " is impossible (corrupt)");
  }
  std::string header(header_size, '\0');
  if (Status s = ReadAll(fd.get(), header.data(), header_size, path, &got); !s.ok()) return s;
  if (got < header_size) return truncated("the header");
  if (Status s = ReadAll(fd.get(), &header_crc, sizeof header_crc, path, &got); !s.ok()) return s;
  if (got < sizeof header_crc) return truncated("the header checksum");
  if (!ChecksumMatches(Crc32(header.data(), header.size()), header_crc)) {
    return Status::DataLoss(path + ": header checksum mismatch (corrupt)");
  }
  snapshot::ReplaySnapshotHeader h;
  if (!h.ParseFromString(header)) return Status::DataLoss(path + ": header does not parse (corrupt)");

  // Another table's snapshot?
  if (h.format_version() != kSnapshotFormatVersion) {
    return Mismatch("format_version", h.format_version(), kSnapshotFormatVersion);
  }
  if (h.layout_hash() != expect.layout_hash) return Mismatch("transition layout hash", h.layout_hash(), expect.layout_hash);
  if (h.obs_dim() != expect.shape.obs_dim) return Mismatch("obs_dim", h.obs_dim(), expect.shape.obs_dim);
  if (h.act_dim() != expect.shape.act_dim) return Mismatch("act_dim", h.act_dim(), expect.shape.act_dim);
  if (h.capacity() != expect.capacity) return Mismatch("replay.capacity", h.capacity(), expect.capacity);
  if (h.sampler() != expect.sampler) {
    const auto name = [](int s) {
      return ReplayConfig::Sampler_IsValid(s) ? ReplayConfig::Sampler_Name(static_cast<ReplayConfig::Sampler>(s))
                                               : std::to_string(s);
    };
    return Mismatch("replay.sampler", name(h.sampler()), name(expect.sampler));
  }
  if (expect.sampler == ReplayConfig::PRIORITIZED && h.alpha() != expect.alpha) {
    return Mismatch("replay.alpha", h.alpha(), expect.alpha);
  }
  if (h.size() < 0 || h.size() > h.capacity()) {
    return Status::InvalidArgument(path + ": size " + std::to_string(h.size()) + " not in [0, capacity]");
  }

  SnapshotContents c;
  c.layout_hash = h.layout_hash();
  c.created_unix_ns = h.created_unix_ns();
  TableState& t = c.table;
  t.shape = expect.shape;
  t.capacity = h.capacity();
  t.prioritized = expect.sampler == ReplayConfig::PRIORITIZED;
  t.alpha = h.alpha();
  t.key_base = h.key_base();
  t.next_key = h.next_key();
  t.head = h.head();
  t.size = h.size();
  t.rng_state = h.rng_state();
  t.counters.capacity = h.capacity();
  t.counters.inserts = h.inserts();
  t.counters.samples = h.samples();
  t.counters.evictions = h.evictions();
  t.counters.priority_updates = h.priority_updates();
  t.counters.stale_priority_updates = h.stale_priority_updates();
  t.counters.rejected_inserts = h.rejected_inserts();
  t.counters.rejected_priority_updates = h.rejected_priority_updates();
  t.limiter = {h.limiter_inserts(), h.limiter_samples(), h.limiter_deletes()};
  for (const snapshot::SenderSequence& s : h.senders()) {
    c.senders.push_back({s.actor_id(), s.incarnation(), s.last_seq_no()});
  }
  c.sequence_gaps = h.sequence_gaps();
  for (size_t i = 1; i < c.senders.size(); ++i) {
    const auto& a = c.senders[i - 1];
    const auto& b = c.senders[i];
    if (std::make_pair(a.actor_id, a.incarnation) >= std::make_pair(b.actor_id, b.incarnation)) {
      return Status::InvalidArgument(path + ": senders are not listed once each in order (actor " +
                                     std::to_string(b.actor_id) + ")");
    }
  }

  // Every block as the header's sizes say, and the file exactly that long,
  // before anything is allocated for them.
  t.items = TransitionBatch(0, t.shape);  // placeholder; sized below once the sizes check out
  std::vector<Column> columns = Columns(t);
  if (h.blocks_size() != static_cast<int>(columns.size())) {
    return Status::DataLoss(path + ": " + std::to_string(h.blocks_size()) + " column blocks, expected " +
                            std::to_string(columns.size()));
  }
  uint64_t expected_bytes = sizeof kMagic + 2 * sizeof(uint32_t) + header_size;
  for (size_t i = 0; i < columns.size(); ++i) {
    const uint64_t want = static_cast<uint64_t>(t.size) * columns[i].per_row * columns[i].elem;
    if (h.blocks(i).name() != columns[i].name || h.blocks(i).bytes() != want) {
      return Status::DataLoss(path + ": block " + std::to_string(i) + " is '" + h.blocks(i).name() + "' of " +
                              std::to_string(h.blocks(i).bytes()) + " bytes, expected '" + columns[i].name + "' of " +
                              std::to_string(want));
    }
    expected_bytes += want;
  }
  if (file_bytes < expected_bytes) {
    return Status::DataLoss(path + " is truncated: " + std::to_string(file_bytes) + " bytes, the header declares " +
                            std::to_string(expected_bytes));
  }
  if (file_bytes > expected_bytes) {
    return Status::DataLoss(path + " has " + std::to_string(file_bytes - expected_bytes) +
                            " bytes after its last block (corrupt)");
  }

  t.items = TransitionBatch(t.size, t.shape);
  if (t.prioritized) t.priorities.assign(t.size, 0.0);
  columns = Columns(t);
  for (size_t i = 0; i < columns.size(); ++i) {
    const uint64_t bytes = h.blocks(i).bytes();
    if (Status s = ReadAll(fd.get(), columns[i].data, bytes, path, &got); !s.ok()) return s;
    if (got < bytes) return truncated(std::string("block '") + columns[i].name + "'");
    if (!ChecksumMatches(Crc32(columns[i].data, bytes), h.blocks(i).crc32())) {
      return Status::DataLoss(path + ": checksum mismatch in block '" + columns[i].name + "' (corrupt)");
    }
  }
  *out = std::move(c);
  return Status::Ok();
}

}  // namespace dtd3::replay
