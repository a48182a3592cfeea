#include "app/bench/learner_bench.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/bench/bench_util.h"
#include "common/nn/policy.h"
#include "common/util/blas_core.h"
#include "idl/config.pb.h"
#include "learner/learner_bench.h"

extern char** environ;

namespace dtd3::bench {
namespace {

using Kind = config::AgentConfig::Kind;

struct KindName {
  const char* name;
  Kind kind;
  config::AgentConfig::Network network = config::AgentConfig::MLP;
};
// td3_set_encoder, dynamic_td3_set_encoder: TD3 / Dynamic-TD3 with
// agent.network SET_ENCODER (the defaults' network on the default
// observation), timed only at the state sizes the encoder takes (72, 87),
// next to td3 (the MLP).
constexpr KindName kKinds[] = {
    {"td3", config::AgentConfig::TD3},
    {"itd3", config::AgentConfig::ITD3},
    {"dynamic_td3", config::AgentConfig::DYNAMIC_TD3},
    {"ddpg", config::AgentConfig::DDPG},
    {"sac", config::AgentConfig::SAC},
    {"td3_ee", config::AgentConfig::TD3_EE},
    {"td3_set_encoder", config::AgentConfig::TD3, config::AgentConfig::SET_ENCODER},
    {"dynamic_td3_set_encoder", config::AgentConfig::DYNAMIC_TD3, config::AgentConfig::SET_ENCODER}};
constexpr char kReferenceName[] = "td3_update_reference.py";
constexpr int kPolicyForwardBatches[] = {16, 64};
// Targets of the issue, judged on the mean over repetitions.
constexpr double kTargetTd3VsReference = 3.0;  // at batch 64
constexpr double kTargetDynamicCost = 1.3;
constexpr double kTargetSgemmFraction = 0.8;  // at batch 256

std::optional<KindName> KindOf(const std::string& name) {
  for (const KindName& k : kKinds) {
    if (name == k.name) return k;
  }
  return std::nullopt;
}

struct ProcessResult {
  bool started = false;
  bool timed_out = false;
  int status = -1;     // exit status, or 128 + signal
  std::string output;  // stdout and stderr, interleaved
  std::string error;   // why it did not start
};

// Runs argv with environment `env`, capturing stdout + stderr, for at most
// timeout_s (then SIGKILL). posix_spawn: nothing runs between fork and exec.
ProcessResult RunCapture(const std::vector<std::string>& argv, const std::vector<std::string>& env, double timeout_s) {
  ProcessResult r;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    r.error = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  std::vector<char*> cargv, cenv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  for (const auto& e : env) cenv.push_back(const_cast<char*>(e.c_str()));
  cenv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, cargv[0], &actions, nullptr, cargv.data(), cenv.data());
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    r.error = "cannot run " + argv[0] + ": " + std::strerror(rc);
    return r;
  }
  r.started = true;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[4096];
  for (;;) {
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(pid, SIGKILL);
      r.timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, 100);
    if (ready < 0 && errno != EINTR) break;
    if (ready <= 0) continue;
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child closed its output (exited)
    r.output.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// The string after "key": "..." in a flat JSON text, unescaped simply.
std::string JsonString(const std::string& json, const std::string& key) {
  const std::string needle = "\"" + key + "\": \"";
  auto at = json.find(needle);
  if (at == std::string::npos) return {};
  std::string s;
  for (at += needle.size(); at < json.size() && json[at] != '"'; ++at) {
    if (json[at] == '\\' && at + 1 < json.size()) ++at;
    s += json[at];
  }
  return s;
}

std::string LastLine(const std::string& text) {
  std::string last, line;
  for (const char c : text + "\n") {
    if (c != '\n') {
      line += c;
      continue;
    }
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
    line.clear();
  }
  return last;
}

// Updates per wall second and per CPU second of the measuring process.
struct Rate {
  double wall = 0, cpu = 0;
};

struct ReferenceRun {
  std::optional<Rate> rate;
  std::string reason;  // when not run
};

// Every environment variable but the thread counts, which follow --threads.
std::vector<std::string> ReferenceEnvironment(int threads) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string s = *e;
    if (s.rfind("OPENBLAS_NUM_THREADS=", 0) == 0 || s.rfind("OMP_NUM_THREADS=", 0) == 0 ||
        s.rfind("MKL_NUM_THREADS=", 0) == 0 || s.rfind(kChildEnv, 0) == 0) {
      continue;
    }
    env.push_back(s);
  }
  for (const char* var : {"OPENBLAS_NUM_THREADS=", "OMP_NUM_THREADS=", "MKL_NUM_THREADS="}) {
    env.push_back(var + std::to_string(threads));
  }
  return env;
}

std::string Arg(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

ReferenceRun RunReference(const LearnerBenchOptions& o, const std::string& script, const config::AgentConfig& c,
                          int obs, int batch) {
  const std::vector<std::string> argv = {o.python,
                                         script,
                                         "--obs",
                                         std::to_string(obs),
                                         "--act",
                                         std::to_string(learner::kBenchActDim),
                                         "--batch",
                                         std::to_string(batch),
                                         "--hidden",
                                         std::to_string(c.hidden()),
                                         "--updates",
                                         std::to_string(o.updates),
                                         "--warmup",
                                         std::to_string(o.warmup),
                                         "--threads",
                                         std::to_string(o.threads),
                                         "--is-weights",
                                         o.is_weights ? "1" : "0",
                                         "--policy-delay",
                                         std::to_string(c.policy_delay()),
                                         "--tau",
                                         Arg(c.tau()),
                                         "--actor-lr",
                                         Arg(c.actor_lr()),
                                         "--critic-lr",
                                         Arg(c.critic_lr()),
                                         "--gamma",
                                         Arg(c.gamma()),
                                         "--n-step",
                                         std::to_string(c.n_step()),
                                         "--reward-scale",
                                         Arg(c.reward_scale()),
                                         "--target-noise",
                                         Arg(c.target_noise()),
                                         "--target-noise-clip",
                                         Arg(c.target_noise_clip())};
  // Generous: eager PyTorch on a loaded core does ~10 updates/s at batch 256.
  const double timeout_s = 120 + 0.5 * (o.warmup + o.updates) * std::max(1, batch / 64);
  const ProcessResult p = RunCapture(argv, ReferenceEnvironment(o.threads), timeout_s);
  ReferenceRun run;
  if (!p.started) {
    run.reason = p.error;
    return run;
  }
  if (p.timed_out) {
    run.reason = "reference timed out after " + Arg(timeout_s) + " s";
    return run;
  }
  for (size_t start = 0; start < p.output.size();) {
    const size_t end = std::min(p.output.find('\n', start), p.output.size());
    const std::string line = p.output.substr(start, end - start);
    if (p.status == 0 && line.find("\"updates_per_s\":") != std::string::npos) {
      const double wall = util::JsonNumber(line, "updates_per_s", -1);
      const double cpu = util::JsonNumber(line, "cpu_updates_per_s", -1);
      if (wall > 0) run.rate = Rate{wall, cpu > 0 ? cpu : NAN};
    }
    start = end + 1;
  }
  if (run.rate) return run;
  std::string why = JsonString(p.output, "reason");
  if (why.empty()) why = LastLine(p.output);
  run.reason = "reference exited with status " + std::to_string(p.status) + (why.empty() ? "" : ": " + why);
  return run;
}

struct Spread {
  double mean = 0, min = 0, max = 0;
  int n = 0;
};

Spread SpreadOf(const std::vector<double>& v) {
  Spread s;
  if (v.empty()) return s;
  s.n = static_cast<int>(v.size());
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  return s;
}

JsonLine SummaryLine(const std::string& metric, const Spread& s, const std::string& unit, int obs, int batch,
                     int threads) {
  JsonLine line("learner", metric, s.mean, unit);
  line.Num("min", s.min).Num("max", s.max).Int("reps", s.n).Int("obs", obs).Int("batch", batch).Int("threads", threads);
  return line;
}

void Validate(const LearnerBenchOptions& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (o.kinds.empty()) fail("--kinds must name at least one agent");
  for (const auto& k : o.kinds) {
    if (!KindOf(k)) {
      fail("--kinds (" + k +
           ") must be among td3, itd3, dynamic_td3, ddpg, sac, td3_ee, td3_set_encoder, dynamic_td3_set_encoder");
    }
  }
  if (o.obs.empty() || o.batches.empty()) fail("--obs and --batch must name at least one size");
  for (int v : o.obs) {
    if (v < 1 || v > 4096) fail("--obs (" + std::to_string(v) + ") must be in [1, 4096]");
  }
  for (int v : o.batches) {
    if (v < 1 || v > 65536) fail("--batch (" + std::to_string(v) + ") must be in [1, 65536]");
  }
  if (o.threads < 1 || o.threads > 64) fail("--threads (" + std::to_string(o.threads) + ") must be in [1, 64]");
  if (o.updates < 1) fail("--updates (" + std::to_string(o.updates) + ") must be >= 1");
  if (o.warmup < 0) fail("--warmup (" + std::to_string(o.warmup) + ") must be >= 0");
  if (o.repetitions < 1) fail("--repetitions (" + std::to_string(o.repetitions) + ") must be >= 1");
  if (!(o.seconds > 0)) fail("--seconds (" + Arg(o.seconds) + ") must be > 0");
}

}  // namespace

std::string DefaultReferenceScript() {
  const std::filesystem::path dir = std::filesystem::path(SelfExe()).parent_path();
  const std::filesystem::path candidates[] = {dir / kReferenceName, dir / ".." / "share" / "dtd3" / kReferenceName};
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec)) return c.lexically_normal().string();
  }
  return candidates[0].string();
}

int RunLearnerBench(const LearnerBenchOptions& o, std::ostream& out) {
  Validate(o);
  nn::SetTorchThreads(o.threads);
  // td3 first (the reference and the ratios pair with it), then the others in order, each once.
  std::vector<std::string> kinds;
  if (std::find(o.kinds.begin(), o.kinds.end(), "td3") != o.kinds.end()) kinds.push_back("td3");
  for (const auto& k : o.kinds) {
    if (std::find(kinds.begin(), kinds.end(), k) == kinds.end()) kinds.push_back(k);
  }
  const bool with_td3 = kinds.front() == "td3";

  // The reference: found and runnable, or one line saying why not.
  const std::string script = o.reference_script.empty() ? DefaultReferenceScript() : o.reference_script;
  std::string no_reference;
  std::error_code ec;
  if (!with_td3) {
    no_reference = "td3 is not among --kinds (the reference is paired with it)";
  } else if (o.teacher_fraction > 0) {
    no_reference = "the reference has no teacher term: --teacher-fraction 0 pairs it with td3";
  } else if (!std::filesystem::is_regular_file(script, ec)) {
    no_reference = "reference script " + script + " not found (--reference-script)";
  } else if (access(o.python.c_str(), X_OK) != 0) {
    no_reference = "python " + o.python + " not found or not executable (--python)";
  }
  auto print_no_reference = [&](int obs, int batch) {
    JsonLine("learner", "reference_updates_per_s", NAN, "updates/s")
        .Str("status", "not_run")
        .Str("reason", no_reference)
        .Str("script", script)
        .Int("obs", obs)
        .Int("batch", batch)
        .Emit(out);
  };
  if (!no_reference.empty()) print_no_reference(o.obs.front(), o.batches.front());

  std::set<std::string> dropped;  // kinds that failed: reported once
  int failures = 0;
  for (int obs : o.obs) {
    for (int batch : o.batches) {
      std::map<std::string, std::vector<std::optional<Rate>>> rate;  // kind -> per repetition
      std::map<std::string, std::vector<double>> fraction, cpu_fraction;  // kind -> sgemm fractions
      std::vector<std::optional<Rate>> reference(static_cast<size_t>(o.repetitions));
      for (int rep = 0; rep < o.repetitions; ++rep) {
        const int hidden = config::AgentConfig().hidden();
        const learner::Gflops sgemm = learner::SgemmGflops(batch, hidden, hidden, o.seconds);
        JsonLine("learner", "sgemm_gflops", sgemm.wall, "GFLOP/s")
            .Num("cpu_gflops", sgemm.cpu)
            .Int("m", batch)
            .Int("k", hidden)
            .Int("n", hidden)
            .Int("threads", o.threads)
            .Int("rep", rep + 1)
            .Str("blas_core", util::DescribeBlasCore())
            .Emit(out);
        for (const std::string& name : kinds) {
          if (dropped.count(name) != 0) continue;
          config::AgentConfig c;
          c.set_kind(KindOf(name)->kind);
          c.set_network(KindOf(name)->network);
          if (c.network() == config::AgentConfig::SET_ENCODER && !nn::SetEncoderTakesStateDim(obs)) {
            if (rep == 0) {
              JsonLine("learner", "updates_per_s", NAN, "updates/s")
                  .Str("agent", name)
                  .Str("status", "skipped")
                  .Str("reason", "the set encoder takes 72 or 87 state values (env.observation EGOCENTRIC)")
                  .Int("obs", obs)
                  .Int("batch", batch)
                  .Emit(out);
            }
            continue;
          }
          learner::UpdateTiming t;
          std::string failure;
          try {
            t = learner::TimeAgentUpdates(c, obs, batch, o.warmup, o.updates, o.is_weights, o.teacher_fraction);
          } catch (const std::exception& e) {  // LibTorch's c10::Error, e.g. out of memory
            failure = e.what();
          }
          if (!failure.empty()) {
            JsonLine("learner", "updates_per_s", NAN, "updates/s")
                .Str("agent", name)
                .Str("status", "failed")
                .Str("reason", failure)
                .Int("obs", obs)
                .Int("batch", batch)
                .Emit(out);
            dropped.insert(name);
            ++failures;
            continue;
          }
          rate[name].resize(static_cast<size_t>(o.repetitions));
          rate[name][static_cast<size_t>(rep)] = Rate{t.updates_per_s, t.cpu_updates_per_s};
          JsonLine line("learner", "updates_per_s", t.updates_per_s, "updates/s");
          line.Str("agent", name)
              .Num("cpu_updates_per_s", t.cpu_updates_per_s)
              .Int("obs", obs)
              .Int("batch", batch)
              .Int("threads", o.threads)
              .Int("rep", rep + 1)
              .Int("updates", t.updates)
              .Bool("is_weights", o.is_weights)
              .Num("teacher_fraction", o.teacher_fraction);
          const auto flops = o.teacher_fraction > 0 ? std::nullopt  // counted without the teacher term
                                                    : learner::UpdateFlops(c, obs, learner::kBenchActDim, batch);
          if (flops) {
            const double gflops = flops->per_update * t.updates_per_s / 1e9;
            const double cpu_gflops = flops->per_update * t.cpu_updates_per_s / 1e9;
            fraction[name].push_back(gflops / sgemm.wall);
            cpu_fraction[name].push_back(cpu_gflops / sgemm.cpu);
            line.Num("mflop_per_update", flops->per_update / 1e6)
                .Num("gflops", gflops)
                .Num("sgemm_fraction", gflops / sgemm.wall)
                .Num("cpu_gflops", cpu_gflops)
                .Num("cpu_sgemm_fraction", cpu_gflops / sgemm.cpu)
                .Str("flop_basis", flops->basis);
          }
          line.Emit(out);
          if (name == "td3" && no_reference.empty()) {
            const ReferenceRun r = RunReference(o, script, c, obs, batch);
            if (r.rate) {
              reference[static_cast<size_t>(rep)] = r.rate;
              JsonLine("learner", "reference_updates_per_s", r.rate->wall, "updates/s")
                  .Str("reference", "pytorch_eager_td3")
                  .Num("cpu_updates_per_s", r.rate->cpu)
                  .Int("obs", obs)
                  .Int("batch", batch)
                  .Int("threads", o.threads)
                  .Int("rep", rep + 1)
                  .Int("updates", o.updates)
                  .Bool("is_weights", o.is_weights)
                  .Emit(out);
            } else {
              no_reference = r.reason;  // not retried: the rest of the run has no reference
              print_no_reference(obs, batch);
            }
          }
        }
      }

      // Summaries, from the repetitions where both sides of a pair ran.
      // Ratio num / den per repetition where both ran: on wall time, and on CPU time.
      auto paired = [&](const std::vector<std::optional<Rate>>& num, const std::vector<std::optional<Rate>>& den,
                        std::vector<double>* cpu) {
        std::vector<double> wall;
        for (size_t i = 0; i < num.size() && i < den.size(); ++i) {
          if (!num[i] || !den[i]) continue;
          wall.push_back(num[i]->wall / den[i]->wall);
          if (std::isfinite(num[i]->cpu) && std::isfinite(den[i]->cpu)) cpu->push_back(num[i]->cpu / den[i]->cpu);
        }
        return wall;
      };
      auto add_cpu = [](JsonLine* line, const std::vector<double>& cpu) {
        if (cpu.empty()) return;
        const Spread c = SpreadOf(cpu);
        line->Num("cpu_mean", c.mean).Num("cpu_min", c.min).Num("cpu_max", c.max);
      };
      for (const std::string& name : kinds) {
        if (rate.count(name) == 0) continue;
        std::vector<double> v, cpu;
        for (const auto& x : rate[name]) {
          if (x) v.push_back(x->wall);
          if (x) cpu.push_back(x->cpu);
        }
        JsonLine line = SummaryLine("updates_per_s_summary", SpreadOf(v), "updates/s", obs, batch, o.threads);
        line.Str("agent", name);
        add_cpu(&line, cpu);
        line.Emit(out);
        if (!fraction[name].empty()) {
          const Spread s = SpreadOf(fraction[name]);
          JsonLine line = SummaryLine("sgemm_fraction_summary", s, "fraction", obs, batch, o.threads);
          line.Str("agent", name);
          add_cpu(&line, cpu_fraction[name]);
          if (batch == 256) line.Str("target", ">= 0.8").Bool("met", s.mean >= kTargetSgemmFraction);
          line.Emit(out);
        }
      }
      if (rate.count("td3") != 0) {
        std::vector<double> cpu;
        const std::vector<double> v = paired(rate["td3"], reference, &cpu);
        if (!v.empty()) {
          const Spread s = SpreadOf(v);
          JsonLine line = SummaryLine("td3_vs_reference", s, "ratio", obs, batch, o.threads);
          line.Str("what", "C++ td3 updates/s / PyTorch eager reference updates/s");
          add_cpu(&line, cpu);
          if (batch == 64) line.Str("target", ">= 3").Bool("met", s.mean >= kTargetTd3VsReference);
          line.Emit(out);
        }
      }
      if (rate.count("td3") != 0 && rate.count("td3_set_encoder") != 0) {
        std::vector<double> cpu;
        const std::vector<double> v = paired(rate["td3"], rate["td3_set_encoder"], &cpu);
        if (!v.empty()) {
          JsonLine line = SummaryLine("set_encoder_cost_vs_mlp", SpreadOf(v), "ratio", obs, batch, o.threads);
          line.Str("what", "time per td3_set_encoder update / time per td3 (MLP) update");
          add_cpu(&line, cpu);
          line.Emit(out);
        }
      }
      if (rate.count("td3") != 0 && rate.count("dynamic_td3") != 0) {
        std::vector<double> cpu;
        const std::vector<double> v = paired(rate["td3"], rate["dynamic_td3"], &cpu);
        if (!v.empty()) {
          const Spread s = SpreadOf(v);
          JsonLine line = SummaryLine("dynamic_td3_cost_vs_td3", s, "ratio", obs, batch, o.threads);
          line.Str("what", "time per dynamic_td3 update / time per td3 update");
          add_cpu(&line, cpu);
          line.Str("target", "<= 1.3").Bool("met", s.mean <= kTargetDynamicCost).Emit(out);
        }
      }
    }
  }

  // The actors' batched policy forward (one call per tick over all env copies).
  for (int obs : o.obs) {
    for (int forward_batch : kPolicyForwardBatches) {
      const double rate =
          learner::PolicyForwardsPerSecond(obs, config::AgentConfig().hidden(), forward_batch, o.seconds);
      JsonLine("learner", "policy_forwards_per_s", rate, "forwards/s")
          .Int("batch", forward_batch)
          .Int("obs", obs)
          .Int("threads", o.threads)
          .Emit(out);
    }
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace dtd3::bench
