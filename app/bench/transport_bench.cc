// `dtd3 bench transport`: how many transitions per second one replay server
// stores, with zero loss, from N synthetic actor processes, next to what raw
// Fast DDS moves with the same messages between the same kind of processes.
//
// Per transport (shm, udp) and actor count (1, 2, 4), two cases:
//   raw:    N writer processes -> 1 reader process that only takes and
//           counts (TypedWriter/TypedReader<TransitionBatch>, Channel::kStream,
//           depth 64 as the real actors and replay server use);
//   stored: N writer processes -> `dtd3 replay` (the real server; capacity
//           2,000,000, min_size_to_sample = capacity so nothing samples:
//           ingest only), counters read from its status topic after it
//           stopped;
//   wrapped: as stored, but the table holds 65,536 transitions, so it has
//           wrapped within the first ~0.15 s and every later insert
//           overwrites the oldest item (the steady state of a long run);
//   mixed:  as stored, but the server samples while it ingests: a
//           learner-like client process keeps 4 requests for batches of 64
//           in flight and answers every batch with a priority update of its
//           64 keys (PRIORITIZED sampler, min_size_to_sample 10,000, no
//           rate limit), as the learner does. Both rates are reported.
//           --sample-rate R paces its requests to R sampled items/s (a
//           learner's demand: 300 updates/s at batch 64 is 19,200), where
//           0 asks as fast as the 4 requests in flight return. The cores
//           each process used over the window (writers, replay server,
//           sampler) say which one bounds the case (docs/BENCHMARKS.md, "The
//           mixed transport case").
// Writers are synthetic actors (no simulator): one message of the real
// size (actor.batch_transitions of obs_dim PolicyStateDim, act_dim 2, finite
// data, valid flags, the dds::TransitionLayout hash), re-sent with
// seq_no 0, 1, 2, ... under a random incarnation. All writers start at one
// wall-clock time after discovery and stop at a common end time, then wait
// for acknowledgements; the rate is (items received or stored) /
// (last acknowledged - first start). Zero loss means stored == sent with no
// rejected batches, no sequence gaps and no failed writes.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/bench/bench_util.h"
#include "app/bench/benches.h"
#include "common/config/config.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/env/types.h"
#include "common/policy/state_dim.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::bench {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using Batch = wire::TransitionBatch;
using BatchType = wire::TransitionBatchPubSubType;
constexpr int kDepth = 64;  // the transitions stream depth of actors and replay server

Batch MakeBatch(const dds::TransitionLayout& layout, int count, uint32_t actor_id, uint64_t incarnation) {
  Batch m;
  m.layout_hash(layout.Hash());
  m.actor_id(actor_id);
  m.incarnation(incarnation);
  m.policy_version(0);
  m.obs_dim(static_cast<uint16_t>(layout.obs_dim));
  m.act_dim(static_cast<uint16_t>(layout.act_dim));
  m.count(static_cast<uint32_t>(count));
  std::mt19937 rng(actor_id);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  m.data().resize(static_cast<size_t>(count) * layout.floats_per_item());
  for (float& v : m.data()) v = u(rng);
  m.flags().assign(static_cast<size_t>(count) * dds::TransitionLayout::kFlagsPerItem, 0);
  for (int i = 0; i < count; i += 50) m.flags()[layout.truncated(count) + i] = 1;
  return m;
}

// The start protocol between the bench and its clients: a client that has
// matched writes `<out>.ready`; once every client is ready the bench writes
// `go` (start_ns, end_ns) into the case directory, so a slow start-up (torch
// loading on a loaded machine) never eats into the measured window. Returns
// false if the bench stopped the client before it said go.
bool WaitForGo(const ChildArgs& a, uint64_t* start_ns, uint64_t* end_ns) {
  WriteFileAtomic(a.at("out") + ".ready", "ready 1\n");
  const std::string go = a.at("go");
  while (!util::StopRequested()) {
    if (std::filesystem::exists(go)) {
      auto kv = ReadKeyValues(go);
      *start_ns = static_cast<uint64_t>(kv["start_ns"]);
      *end_ns = static_cast<uint64_t>(kv["end_ns"]);
      while (WallNanos() < *start_ns && !util::StopRequested()) std::this_thread::sleep_for(1ms);
      return true;
    }
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

// Child: a synthetic actor. Args: config, id, go, out.
int RunWriter(const ChildArgs& a) {
  util::InstallStopSignalHandlers();
  const config::Config cfg = config::LoadConfig(a.at("config"), {});
  const uint32_t id = static_cast<uint32_t>(std::stoul(a.at("id")));
  uint64_t start_ns = 0, end_ns = 0;
  const dds::TransitionLayout layout = policy::TransitionLayoutFor(cfg);
  dds::DdsContext ctx(cfg.transport(), "bench-writer-" + std::to_string(id), dds::SecurityRole::kActor);
  dds::TypedWriter<Batch, BatchType> writer(&ctx, dds::topics::kTransitions, kDepth);
  Batch msg = MakeBatch(layout, cfg.actor().batch_transitions(), id, WallNanos() ^ (uint64_t(getpid()) << 40));
  std::string result;
  if (!writer.WaitForMatch(1, 30s).ok()) {
    WriteFileAtomic(a.at("out"), "matched 0\n");
    return 1;
  }
  if (!WaitForGo(a, &start_ns, &end_ns)) {
    WriteFileAtomic(a.at("out"), "matched 1\nno_go 1\n");
    return 1;
  }
  const uint64_t t0 = WallNanos();
  const double cpu0 = SelfCpuSeconds();
  uint64_t seq = 0, failed = 0;
  while (WallNanos() < end_ns && !util::StopRequested()) {
    msg.seq_no(seq);
    if (!writer.Write(msg, 30s).ok()) {
      ++failed;
      break;
    }
    ++seq;
  }
  const bool acked = writer.WaitForAcks(20s).ok();
  const uint64_t t1 = WallNanos();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "matched 1\nbatches %llu\ntransitions %llu\nfailed %llu\nretries %llu\nacked %d\nstart_ns %llu\n"
                "end_ns %llu\ncpu_s %.3f\nmessage_bytes %zu\n",
                static_cast<unsigned long long>(seq), static_cast<unsigned long long>(seq * msg.count()),
                static_cast<unsigned long long>(failed), static_cast<unsigned long long>(writer.retries()),
                acked ? 1 : 0, static_cast<unsigned long long>(t0), static_cast<unsigned long long>(t1),
                SelfCpuSeconds() - cpu0, Batch::getCdrSerializedSize(msg));
  WriteFileAtomic(a.at("out"), buf);
  return failed == 0 && acked ? 0 : 1;
}

// Child: the raw reader (takes and counts, no table). Args: config, out.
int RunReader(const ChildArgs& a) {
  util::InstallStopSignalHandlers();
  const config::Config cfg = config::LoadConfig(a.at("config"), {});
  dds::DdsContext ctx(cfg.transport(), "bench-reader", dds::SecurityRole::kReplay);
  dds::TypedReader<Batch, BatchType> reader(&ctx, dds::topics::kTransitions, kDepth);
  uint64_t messages = 0, transitions = 0;
  auto count = [&](Batch& m) {
    ++messages;
    transitions += m.count();
  };
  while (!util::StopRequested()) reader.Take(count, 100ms);
  while (reader.Take(count, 0ms) > 0) {
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "messages %llu\ntransitions %llu\ncpu_s %.3f\n",
                static_cast<unsigned long long>(messages), static_cast<unsigned long long>(transitions),
                SelfCpuSeconds());
  WriteFileAtomic(a.at("out"), buf);
  return 0;
}

// Child: a learner-like sampling client. Args: config, go, out.
int RunSampler(const ChildArgs& a) {
  util::InstallStopSignalHandlers();
  const config::Config cfg = config::LoadConfig(a.at("config"), {});
  uint64_t start_ns = 0, end_ns = 0;
  const dds::TransitionLayout layout = policy::TransitionLayoutFor(cfg);
  constexpr int kInFlight = 4, kBatch = 64;
  dds::DdsContext ctx(cfg.transport(), "bench-sampler", dds::SecurityRole::kLearner);
  dds::TypedWriter<wire::SampleRequest, wire::SampleRequestPubSubType> requests(&ctx, dds::topics::kSampleRequests);
  dds::TypedWriter<wire::PriorityUpdate, wire::PriorityUpdatePubSubType> priorities(&ctx, dds::topics::kPriorities);
  dds::TypedReader<wire::SampleBatch, wire::SampleBatchPubSubType> batches(&ctx, dds::topics::kSampleBatches);
  if (!requests.WaitForMatch(1, 30s).ok() || !priorities.WaitForMatch(1, 30s).ok()) {
    WriteFileAtomic(a.at("out"), "matched 0\n");
    return 1;
  }
  if (!WaitForGo(a, &start_ns, &end_ns)) {
    WriteFileAtomic(a.at("out"), "matched 1\nno_go 1\n");
    return 1;
  }
  const double rate = a.count("rate") != 0 ? std::stod(a.at("rate")) : 0.0;
  const double cpu0 = SelfCpuSeconds();
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> td(0.0f, 2.0f);
  wire::SampleRequest request;
  request.layout_hash(layout.Hash());
  request.batch_size(kBatch);
  wire::PriorityUpdate update;
  update.layout_hash(layout.Hash());
  uint64_t next_id = 1, received = 0, items = 0, updates = 0, failed = 0;
  uint64_t first_batch_ns = 0, last_batch_ns = 0;
  const auto on_batch = [&](wire::SampleBatch& b) {
    ++received;
    items += b.count();
    last_batch_ns = WallNanos();
    if (first_batch_ns == 0) first_batch_ns = last_batch_ns;
    update.seq_no(updates);
    update.keys(b.keys());
    update.td_errors().resize(b.keys().size());
    for (float& x : update.td_errors()) x = td(rng);
    if (priorities.Write(update, 1s).ok()) {
      ++updates;
    } else {
      ++failed;
    }
  };
  // Paced: request i (from 0) is due when i * kBatch items would have been
  // served at `rate` since the start.
  const auto due = [&](uint64_t i) {
    return rate <= 0 || static_cast<double>(i) * kBatch <= rate * (WallNanos() - start_ns) * 1e-9;
  };
  while (WallNanos() < end_ns && !util::StopRequested()) {
    while (next_id - 1 - received < kInFlight && due(next_id - 1)) {
      request.request_id(next_id);
      if (!requests.Write(request, 1s).ok()) {
        ++failed;
        break;
      }
      ++next_id;
    }
    batches.Take(on_batch, rate > 0 ? 1ms : 5ms);
  }
  const double cpu_s = SelfCpuSeconds() - cpu0;
  const bool acked = priorities.WaitForAcks(20s).ok();
  char buf[416];
  // The sampling window runs from the first batch (the table reaches
  // min_size_to_sample some time after the start) to the last.
  std::snprintf(buf, sizeof buf,
                "matched 1\nbatches %llu\nitems %llu\npriority_updates %llu\nfailed %llu\nacked %d\n"
                "first_ns %llu\nlast_ns %llu\ncpu_s %.3f\n",
                static_cast<unsigned long long>(received), static_cast<unsigned long long>(items),
                static_cast<unsigned long long>(updates), static_cast<unsigned long long>(failed), acked ? 1 : 0,
                static_cast<unsigned long long>(first_batch_ns), static_cast<unsigned long long>(last_batch_ns), cpu_s);
  WriteFileAtomic(a.at("out"), buf);
  return failed == 0 && acked ? 0 : 1;
}

struct Sent {
  double batches = 0, transitions = 0, failed = 0, retries = 0, cpu_s = 0, message_bytes = 0;
  uint64_t start_ns = ~0ull, end_ns = 0;
  bool ok = true;  // every writer matched, acknowledged and exited 0
  std::vector<double> by_actor;
  double window_s() const { return end_ns > start_ns ? (end_ns - start_ns) * 1e-9 : 0; }
};

enum class Case { kRaw, kStored, kWrapped, kMixed };
constexpr int kWrappedCapacity = 65536;

const char* CaseName(Case c) {
  switch (c) {
    case Case::kRaw:
      return "raw";
    case Case::kStored:
      return "stored";
    case Case::kWrapped:
      return "wrapped";
    case Case::kMixed:
      return "mixed";
  }
  return "?";
}

struct CaseSpec {
  std::string transport;
  int actors = 1;
  Case kind = Case::kStored;
  int index = 0;
  bool secure = false;  // DDS Security from base transport.security_dir
  double sample_rate = 0;  // mixed: the sampler's items/s, 0 = unpaced
  bool raw() const { return kind == Case::kRaw; }
};

// Runs one case; returns its transitions/s (0 on failure) and emits its lines.
double RunCase(const config::Config& base, const CaseSpec& spec, double seconds, double raw_rate, std::ostream& out,
               bool* failed) {
  const std::string tag = std::string(CaseName(spec.kind)) + "-" + spec.transport + std::to_string(spec.actors) +
                          (spec.secure ? "-secure" : "");
  const std::string dir = MakeTempDir("transport-" + tag);
  config::Config cfg = CaseConfig(base, 100 + spec.index,
                                  "bench_" + std::to_string(getpid()) + "_" + std::to_string(spec.index), dir, 0.5);
  cfg.mutable_transport()->set_participant_profile(spec.transport);
  if (!spec.secure) cfg.mutable_transport()->clear_security_dir();
  cfg.mutable_replay()->set_capacity(2000000);
  cfg.mutable_replay()->set_min_size_to_sample(2000000);
  if (spec.kind == Case::kWrapped) {
    cfg.mutable_replay()->set_capacity(kWrappedCapacity);
    cfg.mutable_replay()->set_min_size_to_sample(kWrappedCapacity);
  }
  if (spec.kind == Case::kMixed) {
    cfg.mutable_replay()->set_min_size_to_sample(10000);
    cfg.mutable_replay()->set_sampler(config::ReplayConfig::PRIORITIZED);
    cfg.mutable_replay()->set_samples_per_insert(0);
  }
  const std::string config_path = WriteConfig(cfg, dir);

  ChildSet kids;
  // The status reader exists before the server so its last reports arrive.
  std::unique_ptr<dds::DdsContext> ctx;
  std::unique_ptr<dds::TypedReader<wire::Status, wire::StatusPubSubType>> status;
  if (!spec.raw()) {
    ctx = std::make_unique<dds::DdsContext>(cfg.transport(), "bench-monitor");
    status = std::make_unique<dds::TypedReader<wire::Status, wire::StatusPubSubType>>(ctx.get(), dds::topics::kStatus);
  }
  std::string replay_json;
  auto poll = [&](std::chrono::milliseconds timeout) {
    if (!status) return std::this_thread::sleep_for(timeout);
    status->Take(
        [&](wire::Status& s) {
          if (s.role() == "replay") replay_json = s.json();
        },
        timeout);
  };
  const int server =
      spec.raw()
          ? kids.SpawnSelf("transport", {{"role", "reader"}, {"config", config_path}, {"out", dir + "/reader.txt"}},
                           dir + "/reader.log")
          : kids.Spawn({SelfExe(), "replay", "--config", config_path}, {}, dir + "/replay.log");
  const std::string go = dir + "/go";
  std::vector<std::string> ready_files;
  std::vector<int> writers;
  for (int i = 0; i < spec.actors; ++i) {
    writers.push_back(kids.SpawnSelf("transport",
                                     {{"role", "writer"},
                                      {"config", config_path},
                                      {"id", std::to_string(i)},
                                      {"go", go},
                                      {"out", dir + "/writer" + std::to_string(i) + ".txt"}},
                                     dir + "/writer" + std::to_string(i) + ".log"));
    ready_files.push_back(dir + "/writer" + std::to_string(i) + ".txt.ready");
  }
  int sampler = -1;
  if (spec.kind == Case::kMixed) {
    sampler = kids.SpawnSelf("transport",
                             {{"role", "sampler"},
                              {"config", config_path},
                              {"rate", std::to_string(spec.sample_rate)},
                              {"go", go},
                              {"out", dir + "/sampler.txt"}},
                             dir + "/sampler.log");
    ready_files.push_back(dir + "/sampler.txt.ready");
  }
  // Start once every client matched the server (the server allocated its
  // table before it announced its readers), or after 60 s with whoever is
  // ready (a client that never matched fails the case).
  const auto ready_deadline = Clock::now() + 60s;
  while (Clock::now() < ready_deadline) {
    bool all = true;
    for (const std::string& f : ready_files) all = all && std::filesystem::exists(f);
    if (all) break;
    poll(20ms);
  }
  const uint64_t start_ns = WallNanos() + 200000000ull;
  const uint64_t end_ns = start_ns + static_cast<uint64_t>(seconds * 1e9);
  WriteFileAtomic(go, "start_ns " + std::to_string(start_ns) + "\nend_ns " + std::to_string(end_ns) + "\n");
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds + 60));
  bool server_died = false;
  // The server's CPU from the start to the last writer's end: cores it used.
  if (WallNanos() < start_ns) std::this_thread::sleep_for(std::chrono::nanoseconds(start_ns - WallNanos()));
  const double server_cpu_at_start = ProcessCpuSeconds(kids.pid(server));
  const uint64_t cpu_window_start_ns = WallNanos();
  for (int w : writers) {
    while (!kids.Exited(w) && Clock::now() < deadline) {
      poll(50ms);
      server_died = server_died || kids.Exited(server);
    }
  }
  const double server_cores = (ProcessCpuSeconds(kids.pid(server)) - server_cpu_at_start) /
                              std::max(1e-9, (WallNanos() - cpu_window_start_ns) * 1e-9);
  Sent sent;
  for (int i = 0; i < spec.actors; ++i) {
    const int code = kids.Wait(writers[i], 1s);  // kills a writer stuck past the deadline
    auto kv = ReadKeyValues(dir + "/writer" + std::to_string(i) + ".txt");
    sent.ok = sent.ok && code == 0 && kv["matched"] == 1 && kv["acked"] == 1;
    sent.batches += kv["batches"];
    sent.transitions += kv["transitions"];
    sent.failed += kv["failed"];
    sent.retries += kv["retries"];
    sent.cpu_s += kv["cpu_s"];
    sent.message_bytes = kv["message_bytes"];
    sent.by_actor.push_back(kv["transitions"]);
    if (kv["start_ns"] > 0) sent.start_ns = std::min(sent.start_ns, static_cast<uint64_t>(kv["start_ns"]));
    sent.end_ns = std::max(sent.end_ns, static_cast<uint64_t>(kv["end_ns"]));
  }
  const double window = sent.window_s();
  double rate = 0;
  JsonLine line = [&] {
    if (spec.raw()) {
      kids.Stop(server, 10s);
      auto kv = ReadKeyValues(dir + "/reader.txt");
      rate = window > 0 ? kv["transitions"] / window : 0;
      JsonLine l("transport", "raw_dds_transitions_per_s", rate, "transitions/s");
      l.Num("messages_per_s", window > 0 ? kv["messages"] / window : 0)
          .Num("mb_per_s", window > 0 ? kv["messages"] * sent.message_bytes / window / 1e6 : 0)
          .Int("received", static_cast<int64_t>(kv["transitions"]))
          .Bool("zero_loss", sent.ok && kv["transitions"] == sent.transitions)
          .Num("reader_cpu_s", kv["cpu_s"]);
      return l;
    }
    // Let the server store what is acknowledged, then stop it and keep
    // reading status until it exited (its last report comes at the end).
    const auto settle = Clock::now() + 5s;
    while (Clock::now() < settle &&
           JsonNumber(replay_json, "inserts") + JsonNumber(replay_json, "rejected") < sent.transitions) {
      poll(50ms);
    }
    std::map<std::string, double> sampled;
    if (sampler >= 0) {
      while (!kids.Exited(sampler) && Clock::now() < deadline) poll(50ms);
      sent.ok = kids.Wait(sampler, 1s) == 0 && sent.ok;
      sampled = ReadKeyValues(dir + "/sampler.txt");
    }
    const double server_cpu = ProcessCpuSeconds(kids.pid(server));
    kids.Terminate(server);
    const auto stop_deadline = Clock::now() + 15s;
    while (!kids.Exited(server) && Clock::now() < stop_deadline) poll(50ms);
    server_died = server_died || kids.Wait(server, 1s) != 0;
    poll(0ms);
    const double stored = JsonNumber(replay_json, "inserts", -1);
    const double rejected = JsonNumber(replay_json, "rejected", -1);
    const double gaps = JsonNumber(replay_json, "gap_batches", -1);
    bool per_actor_ok = true;
    for (int i = 0; i < spec.actors; ++i) {
      per_actor_ok = per_actor_ok && JsonNumber(replay_json, std::to_string(i), -1) == sent.by_actor[i];
    }
    const bool zero_loss = sent.ok && !server_died && stored == sent.transitions && rejected == 0 && gaps == 0 &&
                           sent.failed == 0 && per_actor_ok;
    if (!zero_loss) *failed = true;
    rate = window > 0 && stored > 0 ? stored / window : 0;
    JsonLine l("transport", std::string(CaseName(spec.kind)) + "_transitions_per_s", rate, "transitions/s");
    if (sampler >= 0) {
      const double sample_window = (sampled["last_ns"] - sampled["first_ns"]) * 1e-9;
      l.Num("sampled_items_per_s", sample_window > 0 ? sampled["items"] / sample_window : 0)
          .Num("priority_updates_per_s", sample_window > 0 ? sampled["priority_updates"] / sample_window : 0)
          .Int("sampled_items", static_cast<int64_t>(sampled["items"]))
          .Int("sampler_failures", static_cast<int64_t>(sampled["failed"]))
          .Num("sample_rate_asked", spec.sample_rate)
          .Num("sampler_cores", sample_window > 0 ? sampled["cpu_s"] / seconds : 0)
          .Num("sample_window_s", sample_window)
          .Int("applied_priority_updates", static_cast<int64_t>(JsonNumber(replay_json, "priority_updates", -1)));
    }
    l.Int("stored", static_cast<int64_t>(stored))
        .Int("rejected", static_cast<int64_t>(rejected))
        .Int("gap_batches", static_cast<int64_t>(gaps))
        .Bool("zero_loss", zero_loss)
        .Num("raw_transitions_per_s", raw_rate)
        .Num("ratio", raw_rate > 0 ? rate / raw_rate : 0)
        .Num("replay_cpu_s", server_cpu)
        .Num("replay_cores", server_cores)
        .Num("writers_cores", sent.cpu_s / std::max(1e-9, seconds))
        .Str("sampler", config::ReplayConfig::Sampler_Name(cfg.replay().sampler()))
        .Int("capacity", cfg.replay().capacity());
    return l;
  }();
  line.Str("transport", spec.transport)
      .Bool("secure", spec.secure)
      .Int("actors", spec.actors)
      .Int("sent", static_cast<int64_t>(sent.transitions))
      .Int("write_failures", static_cast<int64_t>(sent.failed))
      .Int("write_retries", static_cast<int64_t>(sent.retries))
      .Num("window_s", window)
      .Int("batch_transitions", cfg.actor().batch_transitions())
      .Int("message_bytes", static_cast<int64_t>(sent.message_bytes))
      .Num("writers_cpu_s", sent.cpu_s)
      .Str("logs", dir)
      .Emit(out);
  if (!sent.ok || server_died) *failed = true;
  return rate;
}

}  // namespace

int RunTransportBench(const config::Config& base, std::ostream& out, const TransportBenchOptions& options) {
  if (auto child = ChildArgsFromEnv()) {
    const std::string role = (*child)["role"];
    if (role == "writer") return RunWriter(*child);
    if (role == "reader") return RunReader(*child);
    if (role == "sampler") return RunSampler(*child);
    std::fprintf(stderr, "bench transport: unknown child role '%s'\n", role.c_str());
    return 1;
  }
  for (const std::string& t : options.transports) {
    if (t != "shm" && t != "udp") throw std::invalid_argument("--transports: '" + t + "' is not shm or udp");
  }
  if (!(options.sample_items_per_s >= 0)) {
    throw std::invalid_argument("--sample-rate: " + std::to_string(options.sample_items_per_s) + " is negative");
  }
  for (int n : options.actors) {
    if (n < 1 || n > 64) throw std::invalid_argument("--actors: " + std::to_string(n) + " is outside [1, 64]");
  }
  std::vector<Case> cases;
  for (const std::string& c : options.cases) {
    bool known = false;
    for (Case k : {Case::kRaw, Case::kStored, Case::kWrapped, Case::kMixed}) {
      if (c == CaseName(k)) cases.push_back(k), known = true;
    }
    if (!known) throw std::invalid_argument("--cases: '" + c + "' is not raw, stored, wrapped or mixed");
  }
  const double seconds = options.seconds_per_case;
  bool failed = false;
  int index = 0;
  if (options.secure) {
    // The cost of secure mode: the stored case plain and secure, one after
    // the other in this run, and their ratio.
    for (const std::string& transport : options.transports) {
      for (int actors : options.actors) {
        const double plain =
            RunCase(base, {transport, actors, Case::kStored, index++, false}, seconds, 0, out, &failed);
        const double secured =
            RunCase(base, {transport, actors, Case::kStored, index++, true}, seconds, 0, out, &failed);
        JsonLine("transport", "secure_over_plain_stored", plain > 0 ? secured / plain : 0, "ratio")
            .Str("transport", transport)
            .Int("actors", actors)
            .Num("plain_transitions_per_s", plain)
            .Num("secure_transitions_per_s", secured)
            .Num("target", 0.3)
            .Emit(out);
      }
    }
    return failed ? 1 : 0;
  }
  for (const std::string& transport : options.transports) {
    for (int actors : options.actors) {
      double raw = 0;
      for (Case c : cases) {
        CaseSpec spec{transport, actors, c, index++};
        spec.sample_rate = options.sample_items_per_s;
        const double rate = RunCase(base, spec, seconds, raw, out, &failed);
        if (c == Case::kRaw) raw = rate;
      }
    }
  }
  return failed ? 1 : 0;
}

}  // namespace dtd3::bench
