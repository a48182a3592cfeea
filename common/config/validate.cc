// One validation function per configuration message.
// Each rule throws ConfigError("path (value) must ...").
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/config/config.h"

namespace dtd3::config {
namespace {

template <typename T>
std::string Str(T v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

template <typename T>
void Require(bool ok, const std::string& path, T value, const std::string& rule) {
  if (!ok) throw ConfigError(path + " (" + Str(value) + ") " + rule);
}

void Positive(const std::string& path, double v) { Require(std::isfinite(v) && v > 0, path, v, "must be > 0"); }
void NonNegative(const std::string& path, double v) { Require(std::isfinite(v) && v >= 0, path, v, "must be >= 0"); }
void Probability(const std::string& path, double v) {
  Require(std::isfinite(v) && v >= 0 && v <= 1, path, v, "must be in [0, 1]");
}
void Finite(const std::string& path, double v) { Require(std::isfinite(v), path, v, "must be finite"); }

void ValidateThreat(const ThreatConfig& t, const std::string& p) {
  Positive(p + ".radius_m", t.radius_m());
  NonNegative(p + ".max_speed_mps", t.max_speed_mps());
  NonNegative(p + ".max_accel_mps2", t.max_accel_mps2());
  NonNegative(p + ".spawn_min_distance_m", t.spawn_min_distance_m());
  Positive(p + ".mean_dwell_s", t.mean_dwell_s());
  NonNegative(p + ".ambush_loiter_radius_m", t.ambush_loiter_radius_m());
  NonNegative(p + ".ambush_trigger_m", t.ambush_trigger_m());
  Positive(p + ".patrol_waypoint_tolerance_m", t.patrol_waypoint_tolerance_m());
  NonNegative(p + ".intercept_max_lead_s", t.intercept_max_lead_s());
  if (t.intent_weights_size() > 0) {
    Require(t.intent_weights_size() == 5, p + ".intent_weights", t.intent_weights_size(),
            "must have 5 entries (PURSUIT, INTERCEPT, PATROL, ERRATIC, AMBUSH) or none");
    double sum = 0;
    for (int i = 0; i < t.intent_weights_size(); ++i) {
      NonNegative(p + ".intent_weights[" + Str(i) + "]", t.intent_weights(i));
      sum += t.intent_weights(i);
    }
    Require(sum > 0, p + ".intent_weights", sum, "must not all be 0");
  }
}

void ValidateSensor(const SensorConfig& s, const std::string& p) {
  NonNegative(p + ".calm_std_m", s.calm_std_m());
  NonNegative(p + ".storm_std_m", s.storm_std_m());
  Probability(p + ".p_calm_to_storm", s.p_calm_to_storm());
  Probability(p + ".p_storm_to_calm", s.p_storm_to_calm());
  Probability(p + ".outlier_prob", s.outlier_prob());
  NonNegative(p + ".outlier_min_m", s.outlier_min_m());
  Require(std::isfinite(s.outlier_max_m()) && s.outlier_max_m() >= s.outlier_min_m(), p + ".outlier_max_m",
          s.outlier_max_m(), "must be >= " + p + ".outlier_min_m (" + Str(s.outlier_min_m()) + ")");
  NonNegative(p + ".static_std_m", s.static_std_m());
  NonNegative(p + ".self_pos_std_m", s.self_pos_std_m());
  NonNegative(p + ".self_vel_std_mps", s.self_vel_std_mps());
}

void ValidateReward(const RewardConfig& r, const std::string& p) {
  Finite(p + ".goal", r.goal());
  Finite(p + ".crash", r.crash());
  Finite(p + ".out_of_bounds", r.out_of_bounds());
  Finite(p + ".shaping_per_m", r.shaping_per_m());
  NonNegative(p + ".edge_band_m", r.edge_band_m());
  Finite(p + ".edge_penalty", r.edge_penalty());
  NonNegative(p + ".risk_distance_m", r.risk_distance_m());
  Finite(p + ".risk_penalty", r.risk_penalty());
  Finite(p + ".step_cost", r.step_cost());
}

}  // namespace

void ValidateEnv(const EnvConfig& e, const std::string& p) {
  Positive(p + ".arena_size_m", e.arena_size_m());
  Positive(p + ".dt_s", e.dt_s());
  Require(e.max_steps() > 0, p + ".max_steps", e.max_steps(), "must be > 0");
  NonNegative(p + ".v_min_mps", e.v_min_mps());
  Require(std::isfinite(e.v_max_mps()) && e.v_max_mps() > e.v_min_mps(), p + ".v_max_mps", e.v_max_mps(),
          "must be > " + p + ".v_min_mps (" + Str(e.v_min_mps()) + ")");
  Positive(p + ".u_max_mps2", e.u_max_mps2());
  Positive(p + ".w_max_radps", e.w_max_radps());
  Positive(p + ".uav_radius_m", e.uav_radius_m());
  Positive(p + ".goal_radius_m", e.goal_radius_m());
  NonNegative(p + ".min_start_goal_distance_m", e.min_start_goal_distance_m());
  NonNegative(p + ".spawn_margin_m", e.spawn_margin_m());
  Require(2 * e.spawn_margin_m() < e.arena_size_m(), p + ".spawn_margin_m", e.spawn_margin_m(),
          "must be < half of " + p + ".arena_size_m (" + Str(e.arena_size_m()) + ")");
  const double span = e.arena_size_m() - 2 * e.spawn_margin_m();
  Require(e.min_start_goal_distance_m() < span * std::sqrt(2.0), p + ".min_start_goal_distance_m",
          e.min_start_goal_distance_m(),
          "must be < the diagonal of the spawn area (" + Str(span * std::sqrt(2.0)) + ")");
  Require(e.static_obstacles() >= 0 && e.static_obstacles() <= 3, p + ".static_obstacles", e.static_obstacles(),
          "must be in [0, 3] (observation slots)");
  Require(e.dynamic_obstacles() >= 0 && e.dynamic_obstacles() <= 5, p + ".dynamic_obstacles", e.dynamic_obstacles(),
          "must be in [0, 5] (observation slots)");
  Positive(p + ".static_radius_min_m", e.static_radius_min_m());
  Require(std::isfinite(e.static_radius_max_m()) && e.static_radius_max_m() >= e.static_radius_min_m(),
          p + ".static_radius_max_m", e.static_radius_max_m(),
          "must be >= " + p + ".static_radius_min_m (" + Str(e.static_radius_min_m()) + ")");
  NonNegative(p + ".static_clearance_m", e.static_clearance_m());
  Require(std::isfinite(e.sentinel()) && std::fabs(e.sentinel()) > 1.0, p + ".sentinel", e.sentinel(),
          "must be finite with |sentinel| > 1 (beyond any in-arena relative position)");
  ValidateThreat(e.threat(), p + ".threat");
  ValidateSensor(e.sensor(), p + ".sensor");
  ValidateReward(e.reward(), p + ".reward");
  NonNegative(p + ".cost.safety_margin_m", e.cost().safety_margin_m());
}

namespace {

void ValidateEval(const EvalConfig& v, const std::string& p) {
  Require(v.episodes() > 0, p + ".episodes", v.episodes(), "must be > 0");
  Require(v.num_envs() > 0 && v.num_envs() <= 4096, p + ".num_envs", v.num_envs(), "must be in [1, 4096]");
}

}  // namespace

// The one set of replay rules: the replay server's ValidateReplayConfig
// returns these as a Status.
void ValidateReplay(const ReplayConfig& r, const std::string& p) {
  Require(r.capacity() > 0 && r.capacity() < (int64_t{1} << 31), p + ".capacity", r.capacity(),
          "must be in [1, 2^31 - 1]");
  Require(std::isfinite(r.alpha()) && r.alpha() >= 0, p + ".alpha", r.alpha(), "must be >= 0");
  Probability(p + ".beta_start", r.beta_start());
  Probability(p + ".beta_end", r.beta_end());
  Require(r.beta_anneal_samples() >= 0, p + ".beta_anneal_samples", r.beta_anneal_samples(), "must be >= 0");
  Positive(p + ".priority_eps", r.priority_eps());
  Require(r.min_size_to_sample() >= 1, p + ".min_size_to_sample", r.min_size_to_sample(), "must be >= 1");
  Require(r.min_size_to_sample() <= r.capacity(), p + ".min_size_to_sample", r.min_size_to_sample(),
          "must be <= " + p + ".capacity (" + Str(r.capacity()) + ")");
  NonNegative(p + ".samples_per_insert", r.samples_per_insert());
  NonNegative(p + ".samples_per_insert_error_buffer", r.samples_per_insert_error_buffer());
  NonNegative(p + ".snapshot_every_s", r.snapshot_every_s());
  if (r.samples_per_insert() > 0) {
    // A narrower band can leave both inserts and samples blocked (Reverb).
    const double min_buffer = (r.samples_per_insert() + 1) / 2;
    Require(r.samples_per_insert_error_buffer() >= min_buffer, p + ".samples_per_insert_error_buffer",
            r.samples_per_insert_error_buffer(),
            "must be >= (" + p + ".samples_per_insert + 1) / 2 = " + Str(min_buffer) +
                ", or one insert or sample could never proceed");
  }
}

void ValidateLagrange(const LagrangeConfig& l, const std::string& p) {
  NonNegative(p + ".lr", l.lr());
  Positive(p + ".lambda_max", l.lambda_max());
  Require(std::isfinite(l.lambda_init()) && l.lambda_init() >= 0 && l.lambda_init() <= l.lambda_max(),
          p + ".lambda_init", l.lambda_init(), "must be in [0, " + p + ".lambda_max (" + Str(l.lambda_max()) + ")]");
  NonNegative(p + ".cost_limit", l.cost_limit());
  Require(l.window_episodes() >= 1 && l.window_episodes() <= 100000, p + ".window_episodes", l.window_episodes(),
          "must be in [1, 100000]");
  NonNegative(p + ".kp", l.kp());
  NonNegative(p + ".ki", l.ki());
  NonNegative(p + ".kd", l.kd());
  Require(std::isfinite(l.ema_decay()) && l.ema_decay() >= 0 && l.ema_decay() < 1, p + ".ema_decay", l.ema_decay(),
          "must be in [0, 1)");
  Require(l.d_delay() >= 1 && l.d_delay() <= 100000, p + ".d_delay", l.d_delay(), "must be in [1, 100000]");
}

namespace {

void ValidateAgent(const AgentConfig& a, const std::string& p) {
  Require(a.hidden() > 0 && a.hidden() <= 8192, p + ".hidden", a.hidden(), "must be in [1, 8192]");
  Positive(p + ".actor_lr", a.actor_lr());
  Positive(p + ".critic_lr", a.critic_lr());
  Require(a.batch_size() > 0 && a.batch_size() <= 65536, p + ".batch_size", a.batch_size(), "must be in [1, 65536]");
  Require(std::isfinite(a.gamma()) && a.gamma() >= 0 && a.gamma() < 1, p + ".gamma", a.gamma(), "must be in [0, 1)");
  Require(std::isfinite(a.tau()) && a.tau() > 0 && a.tau() <= 1, p + ".tau", a.tau(), "must be in (0, 1]");
  NonNegative(p + ".target_noise", a.target_noise());
  NonNegative(p + ".target_noise_clip", a.target_noise_clip());
  Require(a.policy_delay() >= 1, p + ".policy_delay", a.policy_delay(), "must be >= 1");
  Positive(p + ".reward_scale", a.reward_scale());
  Require(a.n_step() >= 1 && a.n_step() <= 20, p + ".n_step", a.n_step(), "must be in [1, 20]");
  Require(a.collision_cost_horizon() >= 0 && a.collision_cost_horizon() <= 10000, p + ".collision_cost_horizon",
          a.collision_cost_horizon(), "must be in [0, 10000]");
  ValidateLagrange(a.lagrange(), p + ".lagrange");
  const auto& ee = a.entropy_explorer();
  const std::string ep = p + ".entropy_explorer";
  NonNegative(ep + ".beta0", ee.beta0());
  Require(std::isfinite(ee.decay()) && ee.decay() >= 0 && ee.decay() < 1, ep + ".decay", ee.decay(),
          "must be in [0, 1)");
  Require(ee.k() >= 1 && ee.k() < a.batch_size(), ep + ".k", ee.k(),
          "must be in [1, agent.batch_size (" + Str(a.batch_size()) + "))");
  Require(ee.embed_dim() >= 1 && ee.embed_dim() <= 4096, ep + ".embed_dim", ee.embed_dim(), "must be in [1, 4096]");
  NonNegative(p + ".bc_weight", a.bc_weight());
  Require(a.bc_decay_updates() >= 0, p + ".bc_decay_updates", a.bc_decay_updates(), "must be >= 0");
  Positive(p + ".cost_scale", a.cost_scale());
  NonNegative(p + ".teacher_bc_weight", a.teacher_bc_weight());
  Require(a.teacher_bc_decay_updates() >= 0, p + ".teacher_bc_decay_updates", a.teacher_bc_decay_updates(),
          "must be >= 0");
}

void ValidateActor(const ActorConfig& a, const std::string& p) {
  Require(a.num_envs() > 0 && a.num_envs() <= 4096, p + ".num_envs", a.num_envs(), "must be in [1, 4096]");
  NonNegative(p + ".exploration_noise", a.exploration_noise());
  Require(a.warmup_steps() >= 0, p + ".warmup_steps", a.warmup_steps(), "must be >= 0");
  Require(a.batch_transitions() > 0 && a.batch_transitions() <= 4096, p + ".batch_transitions", a.batch_transitions(),
          "must be in [1, 4096]");
  Require(a.torch_threads() >= 1, p + ".torch_threads", a.torch_threads(), "must be >= 1");
  NonNegative(p + ".max_env_steps_per_s", a.max_env_steps_per_s());
  Require(a.threat_curriculum_steps() >= 0, p + ".threat_curriculum_steps", a.threat_curriculum_steps(),
          "must be >= 0");
  Probability(p + ".teacher_fraction", a.teacher_fraction());
  double mixture_weight = 0;
  for (int i = 0; i < a.mixture_size(); ++i) {
    const auto& m = a.mixture(i);
    const std::string mp = p + ".mixture[" + std::to_string(i) + "]";
    Require(m.static_obstacles() >= 0 && m.static_obstacles() <= 64, mp + ".static_obstacles", m.static_obstacles(),
            "must be in [0, 64]");
    Require(m.dynamic_obstacles() >= 0 && m.dynamic_obstacles() <= 64, mp + ".dynamic_obstacles", m.dynamic_obstacles(),
            "must be in [0, 64]");
    NonNegative(mp + ".weight", m.weight());
    mixture_weight += m.weight();
  }
  if (a.mixture_size() > 0) {
    Require(mixture_weight > 0, p + ".mixture", mixture_weight, "weights must not all be 0");
  }
  NonNegative(p + ".mixture_failure_floor", a.mixture_failure_floor());
}

void ValidateLearner(const LearnerConfig& l, const std::string& p) {
  Require(l.requests_in_flight() >= 1 && l.requests_in_flight() <= kMaxRequestsInFlight, p + ".requests_in_flight",
          l.requests_in_flight(), "must be in [1, " + std::to_string(kMaxRequestsInFlight) + "]");
  Require(l.publish_every_updates() >= 1, p + ".publish_every_updates", l.publish_every_updates(), "must be >= 1");
  Positive(p + ".checkpoint_every_s", l.checkpoint_every_s());
  Require(l.checkpoints_kept() >= 1, p + ".checkpoints_kept", l.checkpoints_kept(), "must be >= 1");
  Require(l.torch_threads() >= 1, p + ".torch_threads", l.torch_threads(), "must be >= 1");
}

// "A.B.C.D:PORT" with octets 0-255 and port 1-65535.
bool Ipv4PortOk(const std::string& e) {
  int octets[4] = {-1, -1, -1, -1};
  int port = -1;
  char tail = 0;
  if (std::sscanf(e.c_str(), "%d.%d.%d.%d:%d%c", &octets[0], &octets[1], &octets[2], &octets[3], &port, &tail) != 5) {
    return false;
  }
  for (int o : octets) {
    if (o < 0 || o > 255) return false;
  }
  for (char c : e) {
    if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.' && c != ':') return false;  // no signs or spaces
  }
  return port >= 1 && port <= 65535;
}

// ';'-separated Ipv4PortOk entries (empty ones skip a server id), at least one, at most 16.
bool DiscoveryServerListOk(const std::string& list) {
  int servers = 0;
  int entries = 0;
  std::string::size_type from = 0;
  while (true) {
    const auto end = list.find(';', from);
    const std::string e = list.substr(from, end == std::string::npos ? std::string::npos : end - from);
    ++entries;
    if (!e.empty()) {
      if (!Ipv4PortOk(e)) return false;
      ++servers;
    }
    if (end == std::string::npos) break;
    from = end + 1;
  }
  return servers > 0 && entries <= 16;
}

void ValidateTransport(const TransportConfig& t, const std::string& p) {
  const std::string& ns = t.run_namespace();
  bool ok = !ns.empty() && ns.size() <= 64;
  for (char c : ns) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  Require(ok, p + ".run_namespace", "\"" + ns + "\"", "must be 1-64 characters of [A-Za-z0-9_-]");
  Require(t.domain_id() >= 0 && t.domain_id() <= 232, p + ".domain_id", t.domain_id(), "must be in [0, 232]");
  // Which role files it holds is checked when a process starts
  // (common/dds/security.h): each process needs only its own.
  if (!t.security_dir().empty()) {
    std::error_code ec;
    Require(std::filesystem::is_regular_file(std::filesystem::path(t.security_dir()) / "governance.p7s", ec),
            p + ".security_dir", "\"" + t.security_dir() + "\"",
            "must be a directory written by deploy/security/make_pki.sh (it has no governance.p7s)");
  }
  if (!t.discovery_server().empty()) {
    const std::string& ds = t.discovery_server();
    Require(DiscoveryServerListOk(ds), p + ".discovery_server", "\"" + ds + "\"",
            "must be IPv4:PORT entries separated by ';' (e.g. \"10.0.0.1:11811\"; an empty entry skips a server id)");
    Require(!t.profiles_file().empty() || t.participant_profile() != "shm", p + ".discovery_server", "\"" + ds + "\"",
            "needs a UDP transport: " + p + ".participant_profile udp or default (or a UDP profile of " + p +
                ".profiles_file), not shm");
  }
}

void ValidateRun(const RunConfig& r, const std::string& p) {
  Require(!r.run_dir().empty(), p + ".run_dir", "\"\"", "must not be empty");
  Require(r.budget_env_steps() >= 0, p + ".budget_env_steps", r.budget_env_steps(), "must be >= 0");
  Require(r.budget_updates() >= 0, p + ".budget_updates", r.budget_updates(), "must be >= 0");
  NonNegative(p + ".budget_seconds", r.budget_seconds());
  Positive(p + ".status_period_s", r.status_period_s());
}

void ValidateMpc(const MpcConfig& m, const std::string& p) {
  Require(m.horizon_steps() > 0 && m.horizon_steps() <= 64, p + ".horizon_steps", m.horizon_steps(),
          "must be in [1, 64]");
  Require(m.samples() > 0, p + ".samples", m.samples(), "must be > 0");
  Require(m.samples() <= 65536, p + ".samples", m.samples(), "must be <= 65536");
  Require(m.iterations() >= 1 && m.iterations() <= 16, p + ".iterations", m.iterations(), "must be in [1, 16]");
  Probability(p + ".refine_std_scale", m.refine_std_scale());
  NonNegative(p + ".accel_noise_std", m.accel_noise_std());
  NonNegative(p + ".turn_noise_std", m.turn_noise_std());
  Require(std::isfinite(m.noise_correlation()) && m.noise_correlation() >= 0 && m.noise_correlation() < 1,
          p + ".noise_correlation", m.noise_correlation(), "must be in [0, 1)");
  NonNegative(p + ".goal_weight", m.goal_weight());
  NonNegative(p + ".heading_weight", m.heading_weight());
  NonNegative(p + ".collision_penalty", m.collision_penalty());
  NonNegative(p + ".clearance_weight", m.clearance_weight());
  Positive(p + ".clearance_margin_m", m.clearance_margin_m());
  NonNegative(p + ".edge_weight", m.edge_weight());
  Positive(p + ".edge_band_m", m.edge_band_m());
  Require(std::isfinite(m.discount()) && m.discount() > 0 && m.discount() <= 1, p + ".discount", m.discount(),
          "must be in (0, 1]");
  NonNegative(p + ".threat_pad_m", m.threat_pad_m());
  NonNegative(p + ".threat_pad_growth_mps", m.threat_pad_growth_mps());
  NonNegative(p + ".static_radius_m", m.static_radius_m());
  Positive(p + ".track_accel_std_mps2", m.track_accel_std_mps2());
  NonNegative(p + ".threat_pad_sigmas", m.threat_pad_sigmas());
  NonNegative(p + ".wall_margin_m", m.wall_margin_m());
  Probability(p + ".hunting_model_threshold", m.hunting_model_threshold());
}

void ValidatePerception(const PerceptionConfig& c, const std::string& p) {
  // Without online training an untrained ATREM would predict noise for the
  // whole run: refuse rather than run it (whether the directory holds a
  // fitting model is checked when it is loaded, atrem_model.h).
  const AtremOnlineConfig& o = c.online();
  const std::string op = p + ".online";
  Require(!c.atrem() || !c.atrem_init().empty() || o.train(), p + ".atrem", "true",
          "needs " + p + ".atrem_init (a model directory written by `dtd3 pretrain-atrem`) or " + op +
              ".train (ATREM trained online by the learner)");
  Require(std::isfinite(o.sample_fraction()) && o.sample_fraction() > 0 && o.sample_fraction() <= 1,
          op + ".sample_fraction", o.sample_fraction(), "must be in (0, 1]");
  Require(o.batch_samples() >= 1 && o.batch_samples() <= 4096, op + ".batch_samples", o.batch_samples(),
          "must be in [1, 4096]");
  Require(o.buffer_samples() >= 1, op + ".buffer_samples", o.buffer_samples(), "must be >= 1");
  Require(o.min_samples() >= 1 && o.min_samples() <= o.buffer_samples(), op + ".min_samples", o.min_samples(),
          "must be in [1, " + op + ".buffer_samples (" + Str(o.buffer_samples()) + ")]");
  Require(o.train_every_updates() >= 1, op + ".train_every_updates", o.train_every_updates(), "must be >= 1");
  const PagKfConfig& f = c.filter();
  const std::string fp = p + ".filter";
  Positive(fp + ".jerk_psd_m2ps5", f.jerk_psd_m2ps5());
  Require(f.window() >= 2 && f.window() <= 64, fp + ".window", f.window(), "must be in [2, 64]");
  Positive(fp + ".r_floor_m2", f.r_floor_m2());
  Positive(fp + ".gate_eta", f.gate_eta());
  Require(std::isfinite(f.initial_r_m2()) && f.initial_r_m2() >= f.r_floor_m2(), fp + ".initial_r_m2", f.initial_r_m2(),
          "must be >= " + fp + ".r_floor_m2 (" + Str(f.r_floor_m2()) + ")");
  Positive(fp + ".initial_pos_var_m2", f.initial_pos_var_m2());
  Positive(fp + ".initial_vel_var_m2ps2", f.initial_vel_var_m2ps2());
  Positive(fp + ".initial_acc_var_m2ps4", f.initial_acc_var_m2ps4());
  const FusionConfig& u = c.fusion();
  const std::string up = p + ".fusion";
  Require(u.horizon_steps() >= 1 && u.horizon_steps() <= 32, up + ".horizon_steps", u.horizon_steps(),
          "must be in [1, 32]");
  Positive(up + ".sigma_b_m", u.sigma_b_m());
  Require(std::isfinite(u.min_confidence()) && u.min_confidence() > 0 && u.min_confidence() <= 1,
          up + ".min_confidence", u.min_confidence(), "must be in (0, 1]");
  Probability(up + ".alpha_constant", u.alpha_constant());
  Positive(up + ".confidence_sigma_ref_m", u.confidence_sigma_ref_m());
  const AtremConfig& a = c.predictor();
  const std::string ap = p + ".predictor";
  Require(a.history_steps() >= 2 && a.history_steps() <= 64, ap + ".history_steps", a.history_steps(),
          "must be in [2, 64]");
  Require(a.embed_width() >= 1 && a.embed_width() <= 1024, ap + ".embed_width", a.embed_width(),
          "must be in [1, 1024]");
  Require(a.lstm_hidden() >= 1 && a.lstm_hidden() <= 1024, ap + ".lstm_hidden", a.lstm_hidden(),
          "must be in [1, 1024]");
  Require(a.attention_heads() >= 1 && (2 * a.lstm_hidden()) % a.attention_heads() == 0, ap + ".attention_heads",
          a.attention_heads(), "must be >= 1 and divide 2 * " + ap + ".lstm_hidden (" + Str(2 * a.lstm_hidden()) + ")");
  Positive(ap + ".learning_rate", a.learning_rate());
  Require(a.batch_size() >= 1, ap + ".batch_size", a.batch_size(), "must be >= 1");
}

// Cross-message rules.
void ValidateAgentAndReplay(const Config& c) {
  const auto kind = c.agent().kind();
  if (kind == AgentConfig::ITD3 || kind == AgentConfig::DYNAMIC_TD3) {
    Require(c.replay().sampler() == ReplayConfig::PRIORITIZED, "replay.sampler",
            ReplayConfig::Sampler_Name(c.replay().sampler()),
            "must be PRIORITIZED for agent.kind " + AgentConfig::Kind_Name(kind) + " (SumTree PER is part of it)");
  }
  // The set encoder reads each slot's body-frame fields (bearing, proximity,
  // relative velocity), which only the EGOCENTRIC layout has.
  if (c.agent().network() == AgentConfig::SET_ENCODER) {
    Require(c.env().observation() == EnvConfig::EGOCENTRIC, "env.observation",
            EnvConfig::ObservationLayout_Name(c.env().observation()),
            "must be EGOCENTRIC for agent.network SET_ENCODER (the encoder reads the body-frame slot fields)");
  }
}

}  // namespace

void Validate(const Config& c) {
  ValidateEnv(c.env(), "env");
  ValidateEval(c.eval(), "eval");
  ValidateReplay(c.replay(), "replay");
  ValidateAgent(c.agent(), "agent");
  ValidateActor(c.actor(), "actor");
  ValidateLearner(c.learner(), "learner");
  ValidateTransport(c.transport(), "transport");
  ValidateRun(c.run(), "run");
  ValidateMpc(c.mpc(), "mpc");
  ValidatePerception(c.perception(), "perception");
  ValidateAgentAndReplay(c);
}

}  // namespace dtd3::config
