// `dtd3 bench weights`: publish-to-applied latency of the policy weights the
// learner broadcasts, at their real size (nn::PolicyNetwork of
// PolicyStateDim x act_dim 2 x agent.hidden, of agent.network; 145,490
// floats = 582 KB with the defaults' set encoder), to 1 and 4 subscriber processes, on Channel::kLatest (as the
// learner and the actors), over the shm profile and over the udp profile
// (loopback here; what actors on other hosts use), each signed with a key
// of its own as a launched run is, after unsigned shm cases with 1 and 4
// subscribers (the reference for what signing adds; sign_p50 and
// verify_p50 lines say what the HMAC costs per bundle).
//
// The publisher (this process) sends a new version at 20 Hz, stamping
// publish_time_ns (CLOCK_REALTIME) just before the write as the learner
// does. Each subscriber process takes as the actor does, checks layout hash,
// size and finiteness, applies it with PolicyNetwork::LoadFlatParameters and
// records now - publish_time_ns; it writes its latencies to a file when
// stopped, which this process reads after reaping it. At least 100 versions
// are published (more if seconds_per_case * 20 is larger). Lines: p50, p99
// and max in ms, with the count received (KEEP_LAST 1 may skip versions
// under load; skipped ones are reported, not hidden), and the same
// percentiles of the transport alone (transport_p50, ...: publish to the
// sample reaching the subscriber's reader, before its take, check,
// verification and load).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "actor/weights_bundle.h"
#include "app/bench/bench_util.h"
#include "app/bench/benches.h"
#include "common/config/config.h"
#include "common/dds/endpoints.h"
#include "common/dds/weights_signature.h"
#include "common/env/types.h"
#include "common/nn/policy.h"
#include "common/policy/policy_head.h"
#include "common/policy/state_dim.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::bench {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using WeightsReader = dds::TypedReader<wire::Weights, wire::WeightsPubSubType>;
using WeightsWriter = dds::TypedWriter<wire::Weights, wire::WeightsPubSubType>;

nn::PolicyNetwork MakeNetwork(const config::Config& cfg) {
  return nn::PolicyNetwork(policy::PolicyStateDim(cfg), env::kActDim, cfg.agent().hidden(), 1,
                           nn::PolicyHead::kDeterministic, policy::NetworkKindFor(cfg.agent()));
}

// Child: one subscriber. Args: config, id, out.
int RunSubscriber(const ChildArgs& a) {
  util::InstallStopSignalHandlers();
  nn::SetTorchThreads(1);
  const config::Config cfg = config::LoadConfig(a.at("config"), {});
  nn::PolicyNetwork network = MakeNetwork(cfg);
  dds::DdsContext ctx(cfg.transport(), "bench-weights-sub-" + a.at("id"), dds::SecurityRole::kActor);
  WeightsReader reader(&ctx, dds::topics::kWeights);
  std::string latencies;
  uint64_t version = 0, rejected = 0;
  // Signed cases: verify as the actor does, and time it.
  std::optional<dds::WeightsKey> key;
  if (!cfg.transport().weights_key_file().empty())
    key.emplace(dds::WeightsKey::FromFile(cfg.transport().weights_key_file()));
  std::string verify_ms;
  actor::BundleExpectation expected;
  expected.policy_layout_hash = network.LayoutHash();
  expected.policy_floats = network.num_parameters();
  std::string transport_ms;  // publish -> reached this reader (the rest is take, check, verify, load)
  auto apply = [&](wire::Weights& w, uint64_t /*writer*/, std::chrono::nanoseconds received) {
    if (w.version() <= version) return;  // transient-local redelivery
    if (key.has_value()) {
      const auto t0 = Clock::now();
      const bool verified = key->Verifies(w);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4f\n", std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      verify_ms += buf;
      if (!verified) {
        ++rejected;
        return;
      }
    }
    actor::BundleParts parts;  // the actor's own check (actor/weights_bundle.h)
    if (!actor::CheckWeightsBundle(w, expected, &parts).ok()) {
      ++rejected;
      return;
    }
    network.LoadFlatParameters(parts.policy->params().data(), parts.policy->params().size());
    version = w.version();
    const double ms = (static_cast<double>(WallNanos()) - static_cast<double>(w.publish_time_ns())) * 1e-6;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f\n", ms);
    latencies += buf;
    std::snprintf(buf, sizeof buf, "%.4f\n",
                  (static_cast<double>(received.count()) - static_cast<double>(w.publish_time_ns())) * 1e-6);
    transport_ms += buf;
  };
  while (!util::StopRequested()) reader.Take(apply, 100ms);
  WriteFileAtomic(a.at("out") + ".rejected", "rejected " + std::to_string(rejected) + "\n");
  WriteFileAtomic(a.at("out") + ".verify", verify_ms);
  WriteFileAtomic(a.at("out") + ".transport", transport_ms);
  WriteFileAtomic(a.at("out"), latencies);
  return 0;
}

// `sign`: the bundles carry the HMAC of a key of the case, which the
// subscribers verify before applying (as a launched run does).
bool RunCase(const config::Config& base, const std::string& transport, int subscribers, bool sign, int index,
             double seconds, std::ostream& out) {
  const std::string dir = MakeTempDir("weights-" + transport + std::to_string(subscribers) + (sign ? "s" : ""));
  config::Config cfg =
      CaseConfig(base, 150 + index, "bench_" + std::to_string(getpid()) + "_w" + std::to_string(index), dir, 1.0);
  cfg.mutable_transport()->set_participant_profile(transport);
  std::optional<dds::WeightsKey> key;
  cfg.mutable_transport()->clear_weights_key_file();
  if (sign) {
    dds::WeightsKey::Create(dir + "/weights.key");
    cfg.mutable_transport()->set_weights_key_file(dir + "/weights.key");
    key.emplace(dds::WeightsKey::FromFile(dir + "/weights.key"));
  }
  const std::string config_path = WriteConfig(cfg, dir);

  nn::PolicyNetwork network = MakeNetwork(cfg);
  wire::Weights msg;
  msg.parts().resize(1);
  wire::WeightsPart& policy = msg.parts()[0];
  policy.name(actor::kPolicyPart);
  policy.layout_hash(network.LayoutHash());
  policy.params(network.FlatParameters());
  dds::DdsContext ctx(cfg.transport(), "bench-weights-pub", dds::SecurityRole::kLearner);
  WeightsWriter writer(&ctx, dds::topics::kWeights);

  ChildSet kids;
  std::vector<int> subs;
  for (int i = 0; i < subscribers; ++i) {
    const std::string id = std::to_string(i);
    subs.push_back(kids.SpawnSelf(
        "weights", {{"role", "subscriber"}, {"config", config_path}, {"id", id}, {"out", dir + "/sub" + id + ".txt"}},
        dir + "/sub" + id + ".log"));
  }
  const bool matched = writer.WaitForMatch(subscribers, 30s).ok();
  std::this_thread::sleep_for(500ms);  // let the readers' side of discovery finish too
  const int versions = std::max(100, static_cast<int>(seconds * 20));
  int unsent = 0;
  std::vector<double> sign_ms;
  auto next = Clock::now();
  for (int v = 1; matched && v <= versions; ++v) {
    next += 50ms;
    std::this_thread::sleep_until(next);
    policy.params()[static_cast<size_t>(v) % policy.params().size()] += 1e-6f;  // a different vector each time
    msg.version(static_cast<uint64_t>(v));
    msg.learner_step(static_cast<uint64_t>(v));
    msg.publish_time_ns(WallNanos());
    if (key.has_value()) {
      const auto t0 = Clock::now();
      key->Sign(&msg);
      sign_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    if (!writer.Write(msg, 1s).ok()) ++unsent;
  }
  writer.WaitForAcks(2s);
  std::this_thread::sleep_for(200ms);
  std::vector<double> all, verify_ms, transport_ms;
  int rejected = 0;
  bool ok = matched && unsent == 0;
  for (int i = 0; i < subscribers; ++i) {
    ok = kids.Stop(subs[i], 10s) == 0 && ok;
    const std::string file = dir + "/sub" + std::to_string(i) + ".txt";
    const std::vector<double> l = ReadNumbers(file);
    all.insert(all.end(), l.begin(), l.end());
    const std::vector<double> v = ReadNumbers(file + ".verify");
    verify_ms.insert(verify_ms.end(), v.begin(), v.end());
    const std::vector<double> t = ReadNumbers(file + ".transport");
    transport_ms.insert(transport_ms.end(), t.begin(), t.end());
    rejected += static_cast<int>(ReadKeyValues(file + ".rejected")["rejected"]);
  }
  ok = ok && rejected == 0 && !all.empty();
  const double bytes = static_cast<double>(wire::Weights::getCdrSerializedSize(msg));
  for (const auto& [metric, p] :
       {std::pair<const char*, double>{"latency_p50", 0.5}, {"latency_p99", 0.99}, {"latency_max", 1.0}}) {
    JsonLine(std::string("weights"), metric, Percentile(all, p), "ms")
        .Num("transport_" + std::string(metric).substr(8), Percentile(transport_ms, p))
        .Str("transport", transport)
        .Int("subscribers", subscribers)
        .Bool("signed", sign)
        .Int("params", static_cast<int64_t>(network.num_parameters()))
        .Int("message_bytes", static_cast<int64_t>(bytes))
        .Int("published", matched ? versions - unsent : 0)
        .Int("applied", static_cast<int64_t>(all.size()))
        .Int("expected", static_cast<int64_t>(matched ? (versions - unsent) * subscribers : 0))
        .Int("rejected", rejected)
        .Num("rate_hz", 20)
        .Bool("ok", ok)
        .Str("logs", dir)
        .Emit(out);
  }
  // What signing costs per bundle: the learner's HMAC, each actor's check.
  for (const auto& [metric, times] :
       {std::pair<const char*, const std::vector<double>*>{"sign_p50", &sign_ms}, {"verify_p50", &verify_ms}}) {
    if (!sign) break;
    JsonLine(std::string("weights"), metric, Percentile(*times, 0.5), "ms")
        .Str("transport", transport)
        .Int("subscribers", subscribers)
        .Int("params", static_cast<int64_t>(network.num_parameters()))
        .Int("count", static_cast<int64_t>(times->size()))
        .Bool("ok", ok && !times->empty())
        .Emit(out);
  }
  return ok;
}

}  // namespace

int RunWeightsBench(const config::Config& base, std::ostream& out, double seconds_per_case) {
  if (auto child = ChildArgsFromEnv()) {
    if ((*child)["role"] == "subscriber") return RunSubscriber(*child);
    std::fprintf(stderr, "bench weights: unknown child role '%s'\n", (*child)["role"].c_str());
    return 1;
  }
  bool ok = true;
  int index = 0;
  // Unsigned shm cases first, 1 and 4 subscribers: the reference for what
  // signing adds, in the same run. Then every case signed, as a launched
  // run publishes.
  for (int subscribers : {1, 4}) ok = RunCase(base, "shm", subscribers, false, index++, seconds_per_case, out) && ok;
  for (const std::string transport : {"shm", "udp"}) {
    for (int subscribers : {1, 4}) {
      ok = RunCase(base, transport, subscribers, true, index++, seconds_per_case, out) && ok;
    }
  }
  return ok ? 0 : 1;
}

}  // namespace dtd3::bench
