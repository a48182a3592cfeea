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
//
// `dtd3 bench scale` runs the same clusters for 1, 2, 4, ... 64 actor
// processes, each paced at a fixed rate (actor.max_env_steps_per_s, e.g.
// 100), with the rate limiter at samples_per_insert 1 so that the offered
// rate, not the learner, sets the ingest, and the learner training. Per
// point: transitions stored per second against the offered rate (with zero
// loss: no rejected batch, no sequence gap, no unsent transition), the
// replay server's CPU seconds per 1,000 stored transitions, the weights'
// publish-to-applied latency p50 / p99 over every actor status in the
// window (each status carries its actor's latest), the replay server's
// insert headroom (the credits in flight), and the resident memory of
// every process, summed and per actor, at the window's end.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/bench/bench_util.h"
#include "app/bench/benches.h"
#include "app/role_common.h"
#include "app/supervisor.h"
#include "common/dds/endpoints.h"
#include "common/plot/line_chart.h"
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

struct ClusterCase {
  int actors = 1;
  const char* bench = "e2e";
  // > 0: the scale-out case (actor.max_env_steps_per_s = pace_env_steps_per_s,
  // replay.samples_per_insert = 1, the scale lines).
  double pace_env_steps_per_s = 0;
};

// One point of the scale-out curve (RunScaleBench's PNG).
struct ScalePoint {
  double actors = 0, offered = 0, stored = 0, replay_cpu_fraction = 0, replay_cpu_per_1k = 0, latency_p50_ms = 0,
         latency_p99_ms = 0, resident_total_mb = 0, resident_per_actor_mb = 0, updates_per_s = 0, headroom = 0;
};

// Latest value of a numeric field of the replay status in the window.
struct ReplaySeen {
  Counter inserts;
  double rejected = 0, gaps = 0, headroom_sum = 0;
  int headroom_n = 0;
};

bool RunCase(const config::Config& base, const ClusterCase& c, int index, double seconds, std::ostream& out,
             ScalePoint* point = nullptr) {
  const int actors = c.actors;
  const bool scale = c.pace_env_steps_per_s > 0;
  const std::string dir = MakeTempDir(std::string(c.bench) + "-" + std::to_string(actors));
  config::Config cfg =
      CaseConfig(base, 170 + index, "bench_" + std::to_string(getpid()) + "_e" + std::to_string(index), dir, 1.0);
  cfg.mutable_replay()->set_min_size_to_sample(std::min<int64_t>(1000, cfg.replay().capacity()));
  cfg.mutable_actor()->set_warmup_steps(1000);
  cfg.mutable_learner()->set_checkpoint_every_s(3600);
  if (scale) {
    cfg.mutable_actor()->set_max_env_steps_per_s(c.pace_env_steps_per_s);
    cfg.mutable_replay()->set_samples_per_insert(1.0);
    // Neither side may wait for the other forever (config.proto's rule).
    cfg.mutable_replay()->set_samples_per_insert_error_buffer(
        std::max(cfg.replay().samples_per_insert_error_buffer(),
                 static_cast<double>(cfg.agent().batch_size() + cfg.actor().num_envs() * actors)));
  }
  const std::string config_path = WriteConfig(cfg, dir);

  dds::DdsContext ctx(cfg.transport(), "bench-e2e-monitor");
  dds::TypedReader<wire::Status, wire::StatusPubSubType> status(&ctx, dds::topics::kStatus);
  app::Supervisor sup;
  const std::string exe = SelfExe();
  auto argv = [&](const std::string& role) { return std::vector<std::string>{exe, role, "--config", config_path}; };
  const std::vector<std::string> actor_command = app::ActorCommandLine(exe);  // the lean dtd3-actor if it is there
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  bool ok = true;
  std::map<uint32_t, Counter> steps;
  std::map<uint32_t, double> unsent;
  Counter updates;
  ReplaySeen replay;
  std::vector<double> latencies_ms;
  double busy_sum = 0, weights_latency_sum = 0;
  int busy_n = 0, weights_latency_n = 0;
  double window_s = 0, startup_s = 0;
  double replay_cpu0 = -1, replay_cpu1 = -1;
  int64_t resident_total = 0, resident_actors = 0;
  std::string why;
  try {
    {
      RedirectOutput quiet(dir + "/cluster.log");  // children inherit it; `out` is untouched meanwhile
      sup.Start("replay", true, argv("replay"));
      sup.Start("learner", true, argv("learner"));
      for (int i = 0; i < actors; ++i) {
        std::vector<std::string> a = actor_command;
        a.insert(a.end(), {"--config", config_path});
        a.push_back("--actor-id");
        a.push_back(std::to_string(i));
        sup.Start("actor-" + std::to_string(i), false, a);
      }
    }
    const pid_t replay_pid = sup.children()[0].pid;
    const auto start = Clock::now();
    const auto startup_deadline = start + std::chrono::seconds(120 + 2 * actors);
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
              unsent[s.id()] = JsonNumber(s.json(), "transitions_unsent");
              if (open && JsonNumber(s.json(), "weights_applied") > 0) {
                weights_latency_sum += JsonNumber(s.json(), "weights_latency_ms");
                latencies_ms.push_back(JsonNumber(s.json(), "weights_latency_ms"));
                ++weights_latency_n;
              }
            } else if (s.role() == "learner") {
              learner_updates = JsonNumber(s.json(), "updates");
              if (open) {
                updates.Add(t, learner_updates);
                busy_sum += JsonNumber(s.json(), "busy_fraction");
                ++busy_n;
              }
            } else if (s.role() == "replay") {
              replay.rejected = JsonNumber(s.json(), "rejected");
              replay.gaps = JsonNumber(s.json(), "gap_batches");
              if (open) {
                replay.inserts.Add(t, JsonNumber(s.json(), "inserts"));
                replay.headroom_sum += JsonNumber(s.json(), "insert_headroom");
                ++replay.headroom_n;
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
        replay_cpu0 = ProcessCpuSeconds(replay_pid);
      }
      if (!open && now > startup_deadline) {
        ok = false;
        why = "the learner did not start updating, or not every actor reported, in time";
        break;
      }
      if (open && now >= close_at) {
        replay_cpu1 = ProcessCpuSeconds(replay_pid);
        for (const app::ChildProcess& child : sup.children()) {
          const int64_t rss = std::max<int64_t>(0, ProcessResidentBytes(child.pid));
          resident_total += rss;
          if (child.name.rfind("actor-", 0) == 0) resident_actors += rss;
        }
        break;
      }
    }
    window_s = updates.t1 - updates.t0;
  } catch (...) {
    sup.Stop("", 10s);
    throw;
  }
  bool clean = sup.Stop("actor-", 10s + std::chrono::milliseconds(200 * actors));
  clean = sup.Stop("learner", 60s) && clean;
  clean = sup.Stop("replay", 10s) && clean;
  for (const app::ChildProcess& child : sup.children()) ok = ok && child.exit_code == 0;
  if (!clean && why.empty()) why = "some processes had to be killed";
  ok = ok && clean && updates.reports >= 2;
  double env_rate = 0;
  for (const auto& [id, counter] : steps) env_rate += counter.Rate();
  const double update_rate = updates.Rate();
  const double busy = busy_n > 0 ? busy_sum / busy_n : 0;
  auto line = [&](const char* metric, double value, const char* unit) {
    JsonLine l(c.bench, metric, value, unit);
    l.Int("actors", actors)
        .Str("scenario", cfg.scenario())
        .Str("transport", cfg.transport().participant_profile())
        .Int("num_envs", cfg.actor().num_envs())
        .Num("window_s", window_s)
        .Num("startup_s", startup_s)
        .Num("updates_per_env_step", env_rate > 0 ? update_rate / env_rate : 0)
        .Num("weights_latency_ms", weights_latency_n > 0 ? weights_latency_sum / weights_latency_n : 0)
        .Bool("ok", ok)
        .Str("actor_exe", actor_command.size() == 1 ? "dtd3-actor (lean)" : "dtd3 actor")
        .Str("logs", dir);
    if (scale) l.Num("pace_env_steps_per_s", c.pace_env_steps_per_s);
    if (!why.empty()) l.Str("error", why);
    return l;
  };
  if (!scale) {
    line("env_steps_per_s", env_rate, "steps/s").Emit(out);
    line("updates_per_s", update_rate, "updates/s").Emit(out);
    line("busy_fraction", busy, "fraction").Emit(out);
    return ok;
  }
  double unsent_total = 0;
  for (const auto& [id, n] : unsent) unsent_total += n;
  const double stored_rate = replay.inserts.Rate();
  const double stored = replay.inserts.v1 - replay.inserts.v0;
  const bool zero_loss = ok && replay.rejected == 0 && replay.gaps == 0 && unsent_total == 0;
  const double replay_cpu = replay_cpu1 >= 0 && replay_cpu0 >= 0 ? replay_cpu1 - replay_cpu0 : -1;
  // -1: the replay server's CPU time could not be read.
  const ScalePoint p{static_cast<double>(actors),
                     actors * c.pace_env_steps_per_s,
                     stored_rate,
                     replay_cpu >= 0 && window_s > 0 ? replay_cpu / window_s : -1,
                     replay_cpu >= 0 && stored > 0 ? 1000 * replay_cpu / stored : -1,
                     Percentile(latencies_ms, 0.5),
                     Percentile(latencies_ms, 0.99),
                     resident_total / 1048576.0,
                     actors > 0 ? resident_actors / 1048576.0 / actors : 0,
                     update_rate,
                     replay.headroom_n > 0 ? replay.headroom_sum / replay.headroom_n : 0};
  if (point != nullptr) *point = p;
  line("stored_transitions_per_s", p.stored, "transitions/s")
      .Num("offered_transitions_per_s", p.offered)
      .Num("env_steps_per_s", env_rate)
      .Bool("zero_loss", zero_loss)
      .Num("replay_cpu_s_per_1k", p.replay_cpu_per_1k)
      .Num("replay_cpu_fraction", p.replay_cpu_fraction)
      .Num("weights_latency_p50_ms", p.latency_p50_ms)
      .Num("weights_latency_p99_ms", p.latency_p99_ms)
      .Int("weights_latency_samples", static_cast<int64_t>(latencies_ms.size()))
      .Num("insert_headroom_mean", p.headroom)
      .Num("resident_mb_total", p.resident_total_mb)
      .Num("resident_mb_per_actor", p.resident_per_actor_mb)
      .Num("updates_per_s", p.updates_per_s)
      .Num("busy_fraction", busy)
      .Num("rejected", replay.rejected)
      .Num("gap_batches", replay.gaps)
      .Num("transitions_unsent", unsent_total)
      .Emit(out);
  return ok && zero_loss;
}

// The curve, one chart per measure against the actor count.
void WriteScalePng(const std::vector<ScalePoint>& points, const ScaleBenchOptions& options, const std::string& path) {
  auto series = [&](const char* label, double ScalePoint::*field) {
    plot::LineSeries s;
    s.label = label;
    for (const ScalePoint& p : points) {
      s.x.push_back(p.actors);
      s.y.push_back(p.*field >= 0 ? p.*field : NAN);  // -1 (not measured) is not drawn
    }
    return s;
  };
  auto chart = [&](const char* title, const char* y_label, std::vector<plot::LineSeries> s) {
    plot::LineChart c;
    c.title = title;
    c.x_label = "actor processes";
    c.y_label = y_label;
    c.series = std::move(s);
    c.x_includes_zero = true;
    c.y_includes_zero = true;
    return c;
  };
  const std::vector<plot::LineChart> charts = {
      chart("transitions", "transitions/s",
            {series("offered", &ScalePoint::offered), series("stored", &ScalePoint::stored)}),
      chart(
          "replay server CPU", "cores; CPU-ms per 1,000 stored",
          {series("cores", &ScalePoint::replay_cpu_fraction), series("ms per 1,000", &ScalePoint::replay_cpu_per_1k)}),
      chart("weights publish-to-applied", "ms",
            {series("p50", &ScalePoint::latency_p50_ms), series("p99", &ScalePoint::latency_p99_ms)}),
      chart("resident memory", "MB",
            {series("all processes", &ScalePoint::resident_total_mb),
             series("per actor", &ScalePoint::resident_per_actor_mb)}),
      chart("learner", "updates/s", {series("updates/s", &ScalePoint::updates_per_s)}),
  };
  char title[160];
  std::snprintf(title, sizeof title, "dtd3 bench scale: actors paced at %.0f env steps/s, %.0f s per point",
                options.pace_env_steps_per_s, options.seconds_per_case);
  plot::WriteChartGridPng(charts, 3, title, path);
}

}  // namespace

int RunE2eBench(const config::Config& base, std::ostream& out, double seconds_per_case) {
  bool ok = true;
  int index = 0;
  for (int actors : {1, 2, 4}) ok = RunCase(base, {actors}, index++, seconds_per_case, out) && ok;
  return ok ? 0 : 1;
}

int RunScaleBench(const config::Config& base, std::ostream& out, const ScaleBenchOptions& options) {
  for (int n : options.actors) {
    if (n < 1 || n > 256) throw std::invalid_argument("--actors: " + std::to_string(n) + " is outside [1, 256]");
  }
  if (!(options.pace_env_steps_per_s > 0)) throw std::invalid_argument("--pace must be > 0 env steps/s");
  bool ok = true;
  int index = 20;
  std::vector<ScalePoint> points;
  for (int actors : options.actors) {
    ScalePoint p;
    ok = RunCase(base, {actors, "scale", options.pace_env_steps_per_s}, index++, options.seconds_per_case, out, &p) &&
         ok;
    points.push_back(p);
  }
  if (!options.png.empty()) WriteScalePng(points, options, options.png);
  return ok ? 0 : 1;
}

}  // namespace dtd3::bench
