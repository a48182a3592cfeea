// `dtd3 bench e2e`: whole local clusters, as `dtd3 launch` starts them (one
// `dtd3 replay`, one `dtd3 learner`, N `dtd3 actor` processes through
// app::Supervisor, a resolved config file in a temp run directory), for
// N = 1, 2, 4 on the loaded configuration (`base`, e.g. the s3d5 preset),
// with replay.min_size_to_sample 1000, actor.warmup_steps 1000, no budgets
// and a status every second.
//
// The window opens once the learner reports updates and every actor has
// reported, and lasts `seconds_per_case`. Rates come from the cumulative
// counters of the status topic (actors' env_steps, the learner's updates)
// between the first and the last report inside the window, timed by each
// report's time_ns, so they do not depend on when a report happened to
// arrive; busy_fraction is the mean of the learner's reports in the window.
// Lines per case: env_steps_per_s (sum over actors), updates_per_s,
// busy_fraction. Children are stopped in launch's order (actors, learner,
// replay), and killed if they do not stop in time.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "app/bench/bench_util.h"
#include "app/bench/benches.h"
#include "app/supervisor.h"
#include "common/dds/endpoints.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::bench {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// First and last (time, cumulative counter) of one process inside the window.
struct Counter {
  double t0 = 0, v0 = 0, t1 = 0, v1 = 0;
  int reports = 0;
  void Add(double t, double v) {
    if (reports++ == 0) {
      t0 = t;
      v0 = v;
    }
    t1 = t;
    v1 = v;
  }
  double Rate() const { return t1 > t0 ? (v1 - v0) / (t1 - t0) : 0; }
};

bool RunCase(const config::Config& base, int actors, int index, double seconds, std::ostream& out) {
  const std::string dir = MakeTempDir("e2e-" + std::to_string(actors));
  config::Config cfg =
      CaseConfig(base, 170 + index, "bench_" + std::to_string(getpid()) + "_e" + std::to_string(index), dir, 1.0);
  cfg.mutable_replay()->set_min_size_to_sample(std::min<int64_t>(1000, cfg.replay().capacity()));
  cfg.mutable_actor()->set_warmup_steps(1000);
  cfg.mutable_learner()->set_checkpoint_every_s(3600);
  const std::string config_path = WriteConfig(cfg, dir);

  dds::DdsContext ctx(cfg.transport(), "bench-e2e-monitor");
  dds::TypedReader<wire::Status, wire::StatusPubSubType> status(&ctx, dds::topics::kStatus);
  app::Supervisor sup;
  const std::string exe = SelfExe();
  auto argv = [&](const std::string& role) { return std::vector<std::string>{exe, role, "--config", config_path}; };
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  bool ok = true;
  std::map<uint32_t, Counter> steps;
  Counter updates;
  double busy_sum = 0, weights_latency_sum = 0;
  int busy_n = 0, weights_latency_n = 0;
  double window_s = 0, startup_s = 0;
  std::string why;
  try {
    {
      RedirectOutput quiet(dir + "/cluster.log");  // children inherit it; `out` is untouched meanwhile
      sup.Start("replay", true, argv("replay"));
      sup.Start("learner", true, argv("learner"));
      for (int i = 0; i < actors; ++i) {
        auto a = argv("actor");
        a.push_back("--actor-id");
        a.push_back(std::to_string(i));
        sup.Start("actor-" + std::to_string(i), false, a);
      }
    }
    const auto start = Clock::now();
    const auto startup_deadline = start + 120s;
    bool open = false;
    Clock::time_point close_at;
    double learner_updates = 0;
    std::map<uint32_t, bool> reporting;
    while (true) {
      status.Take(
          [&](wire::Status& s) {
            const double t = static_cast<double>(s.time_ns()) * 1e-9;
            if (s.role() == "actor") {
              reporting[s.id()] = true;
              if (open) steps[s.id()].Add(t, JsonNumber(s.json(), "env_steps"));
              if (open && JsonNumber(s.json(), "weights_applied") > 0) {
                weights_latency_sum += JsonNumber(s.json(), "weights_latency_ms");
                ++weights_latency_n;
              }
            } else if (s.role() == "learner") {
              learner_updates = JsonNumber(s.json(), "updates");
              if (open) {
                updates.Add(t, learner_updates);
                busy_sum += JsonNumber(s.json(), "busy_fraction");
                ++busy_n;
              }
            }
          },
          50ms);
      for (int i : sup.Poll()) {
        ok = false;
        why = sup.children()[i].name + " exited with status " + std::to_string(sup.children()[i].exit_code);
      }
      if (!ok) break;
      const auto now = Clock::now();
      if (!open && learner_updates > 0 && static_cast<int>(reporting.size()) == actors) {
        open = true;
        startup_s = std::chrono::duration<double>(now - start).count();
        close_at = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
      }
      if (!open && now > startup_deadline) {
        ok = false;
        why = "the learner did not start updating within 120 s";
        break;
      }
      if (open && now >= close_at) break;
    }
    window_s = updates.t1 - updates.t0;
  } catch (...) {
    sup.Stop("", 10s);
    throw;
  }
  bool clean = sup.Stop("actor-", 10s);
  clean = sup.Stop("learner", 60s) && clean;
  clean = sup.Stop("replay", 10s) && clean;
  for (const app::ChildProcess& c : sup.children()) ok = ok && c.exit_code == 0;
  if (!clean && why.empty()) why = "some processes had to be killed";
  ok = ok && clean && updates.reports >= 2;
  double env_rate = 0;
  for (const auto& [id, c] : steps) env_rate += c.Rate();
  const double update_rate = updates.Rate();
  const double busy = busy_n > 0 ? busy_sum / busy_n : 0;
  auto line = [&](const char* metric, double value, const char* unit) {
    JsonLine l("e2e", metric, value, unit);
    l.Int("actors", actors)
        .Str("scenario", cfg.scenario())
        .Str("transport", cfg.transport().participant_profile())
        .Int("num_envs", cfg.actor().num_envs())
        .Num("window_s", window_s)
        .Num("startup_s", startup_s)
        .Num("updates_per_env_step", env_rate > 0 ? update_rate / env_rate : 0)
        .Num("weights_latency_ms", weights_latency_n > 0 ? weights_latency_sum / weights_latency_n : 0)
        .Bool("ok", ok)
        .Str("logs", dir);
    if (!why.empty()) l.Str("error", why);
    l.Emit(out);
  };
  line("env_steps_per_s", env_rate, "steps/s");
  line("updates_per_s", update_rate, "updates/s");
  line("busy_fraction", busy, "fraction");
  return ok;
}

}  // namespace

int RunE2eBench(const config::Config& base, std::ostream& out, double seconds_per_case) {
  bool ok = true;
  int index = 0;
  for (int actors : {1, 2, 4}) ok = RunCase(base, actors, index++, seconds_per_case, out) && ok;
  return ok ? 0 : 1;
}

}  // namespace dtd3::bench
