// The `dtd3` Python module (pybind11): the simulator as a Gymnasium-style
// vector environment, trained policies and the planners as callables, and
// the evaluator that `dtd3 eval` runs. docs/PYTHON.md is its user guide.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/observation_names.h"
#include "common/env/types.h"
#include "common/env/vec_env.h"
#include "common/eval/evaluator.h"
#include "common/plot/line_chart.h"
#include "python/py_policy.h"
#include "python/py_vector_env.h"
#include "python/scenario_config.h"

namespace dtd3::python {
namespace {

// overrides as {"env.dynamic_obstacles": 4, ...} or ["env.dynamic_obstacles=4", ...].
std::vector<std::string> Overrides(const py::object& overrides) {
  std::vector<std::string> out;
  if (overrides.is_none()) return out;
  if (py::isinstance<py::dict>(overrides)) {
    for (const auto& item : overrides.cast<py::dict>()) {
      std::string value;
      if (py::isinstance<py::bool_>(item.second)) {
        value = item.second.cast<bool>() ? "true" : "false";
      } else {
        value = py::str(item.second);
      }
      out.push_back(py::str(item.first).cast<std::string>() + "=" + value);
    }
    return out;
  }
  if (py::isinstance<py::str>(overrides)) {
    throw py::type_error("overrides: a dict {'path': value} or a list of 'path=value', not a string");
  }
  for (const auto& item : overrides) out.push_back(py::str(item));
  return out;
}

// A Python callable obs [n, D] -> actions [n, 2] as a BatchPolicy (called
// with the GIL held; its exceptions propagate out of the evaluator).
class CallablePolicy : public policy::BatchPolicy {
 public:
  CallablePolicy(py::function fn, int obs_dim) : fn_(std::move(fn)), obs_dim_(obs_dim) {}
  std::string name() const override {
    py::gil_scoped_acquire gil;
    return py::hasattr(fn_, "__name__") ? py::str(fn_.attr("__name__")).cast<std::string>() : "callable";
  }
  int obs_dim() const override { return obs_dim_; }
  int act_dim() const override { return env::kActDim; }
  void Act(const float* obs, int n, float* actions) override {
    py::gil_scoped_acquire gil;
    py::array_t<float> rows({n, obs_dim_});
    std::copy(obs, obs + static_cast<size_t>(n) * obs_dim_, rows.mutable_data());
    const FloatArray out = py::cast<FloatArray>(fn_(rows));
    if (out.size() != static_cast<py::ssize_t>(n) * env::kActDim) {
      throw py::value_error("the policy returned " + std::to_string(out.size()) + " values for " + std::to_string(n) +
                            " observations, expected " + std::to_string(n * env::kActDim) + " ([n, 2])");
    }
    std::copy(out.data(), out.data() + out.size(), actions);
  }

 private:
  py::function fn_;
  int obs_dim_;
};

py::dict Evaluate(const py::object& policy, const std::string& scenario, std::optional<int> episodes,
                  std::optional<uint64_t> seed, std::optional<int> num_envs, const py::object& overrides,
                  bool return_episodes) {
  const std::vector<std::string> sets = Overrides(overrides);
  config::Config cfg = LoadScenarioConfig(scenario, sets);
  if (episodes.has_value()) {
    if (*episodes <= 0) throw py::value_error("episodes (" + std::to_string(*episodes) + ") must be > 0");
    cfg.mutable_eval()->set_episodes(*episodes);
  }
  if (seed.has_value()) cfg.mutable_eval()->set_seed(*seed);
  if (num_envs.has_value()) {
    if (*num_envs <= 0) throw py::value_error("num_envs (" + std::to_string(*num_envs) + ") must be > 0");
    cfg.mutable_eval()->set_num_envs(*num_envs);
  }
  std::shared_ptr<PyPolicy> source;
  if (py::isinstance<py::str>(policy)) {
    source = PyPolicy::Planner(policy.cast<std::string>());
  } else if (py::isinstance<PyPolicy>(policy)) {
    source = policy.cast<std::shared_ptr<PyPolicy>>();
  } else if (!py::isinstance<py::function>(policy)) {
    throw py::type_error("policy: a dtd3.Policy, a planner name (apf, mpc, mpc-oracle) or a callable obs -> actions");
  }
  std::unique_ptr<policy::BatchPolicy> batch_policy;
  if (source) {
    batch_policy = source->Build(&cfg, sets, cfg.eval().num_envs());
  } else {
    batch_policy = std::make_unique<CallablePolicy>(policy.cast<py::function>(), env::ObservationDim(cfg.env()));
  }
  eval::EvalOptions options;
  options.episodes = cfg.eval().episodes();
  options.seed = cfg.eval().seed();
  options.num_envs = cfg.eval().num_envs();
  eval::EvalResult result;
  {
    py::gil_scoped_release release;  // a callable policy takes it back
    result = eval::Evaluate(cfg.env(), batch_policy.get(), options);
  }
  report::EvalReport report = eval::Aggregate(result.episodes);
  report.set_scenario(cfg.scenario());
  report.set_policy(batch_policy->name());
  report.set_seed(options.seed);
  if (source && source->checkpoint() != nullptr) report.set_checkpoint(source->checkpoint()->dir());
  report.set_decision_ms(result.decision_ms);
  py::dict out = py::module_::import("json").attr("loads")(eval::ReportToJson(report));
  if (return_episodes) {
    py::list rows;
    for (const env::EpisodeMetrics& m : result.episodes) {
      py::dict row;
      row["outcome"] = env::OutcomeName(m.outcome);
      row["steps"] = m.steps;
      row["flight_time_s"] = m.flight_time_s;
      row["trajectory_m"] = m.trajectory_m;
      row["energy"] = m.energy;
      row["cost"] = m.episode_cost;
      row["return"] = m.episode_return;
      row["min_gap_m"] = m.min_gap_m;
      rows.append(row);
    }
    out["episodes"] = rows;
  }
  return out;
}

}  // namespace
}  // namespace dtd3::python

PYBIND11_MODULE(dtd3, m) {
  using namespace dtd3;          // NOLINT: the module's body names the project's types
  using namespace dtd3::python;  // NOLINT
  m.doc() =
      "Dynamic-TD3's simulator, trained policies, planners and evaluator from Python (docs/PYTHON.md).\n\n"
      "  env = dtd3.make_env('s3d5', num_envs=8, seed=1)\n"
      "  obs, info = env.reset()\n"
      "  obs, reward, terminated, truncated, info = env.step(actions)   # info['cost'], info['outcome']\n"
      "  policy = dtd3.load_policy('runs/x/checkpoint')\n"
      "  report = dtd3.evaluate(policy, 's3d5', episodes=200, seed=1)   # dtd3 eval's report";
  py::register_exception<config::ConfigError>(m, "ConfigError", PyExc_ValueError);
  py::list outcomes;
  for (int o = 0; o <= static_cast<int>(env::Outcome::kTimeout); ++o) {
    outcomes.append(env::OutcomeName(static_cast<env::Outcome>(o)));
  }
  m.attr("OUTCOMES") = py::tuple(outcomes);
  m.attr("ACT_DIM") = env::kActDim;

  py::class_<PyVectorEnv>(m, "VectorEnv",
                          "K simulator copies with Gymnasium's vector API (autoreset in the same step); make it "
                          "with dtd3.make_env.")
      .def("reset", &PyVectorEnv::Reset, py::arg("seed") = py::none(), py::arg("options") = py::none(),
           "reset(seed=None, options=None) -> (obs [K, D] float32, info). seed restarts the episode seeds' rule "
           "from it; options={'episode_seeds': [K ints]} plays copy i's first episode from seeds[i] itself "
           "(dtd3.evaluation_seed(seed, e) is dtd3 eval's episode e).")
      .def("step", &PyVectorEnv::Step, py::arg("actions"),
           "step(actions [K, 2] in [-1, 1]) -> (obs, reward, terminated, truncated, info). terminated: goal, "
           "collision or out of bounds; truncated: the step limit. info['cost'] (float32 [K]), info['outcome'] "
           "(int8 codes into dtd3.OUTCOMES), info['final_observation'] / info['_final_observation'], "
           "info['episode'] (the ended episodes' metrics) / info['_episode']. A finished copy's obs row is "
           "already its next episode's first observation.")
      .def_property_readonly("num_envs", &PyVectorEnv::num_envs)
      .def_property_readonly("obs_dim", &PyVectorEnv::obs_dim)
      .def_property_readonly("act_dim", [](const PyVectorEnv&) { return env::kActDim; })
      .def_property_readonly(
          "observation_names", [](const PyVectorEnv& e) { return env::ObservationNames(e.config().env()); },
          "the name of every observation value, in order (common/env/observation_names.h)")
      .def_property_readonly("observation_shape", [](const PyVectorEnv& e) { return py::make_tuple(e.obs_dim()); })
      .def_property_readonly("action_low", [](const PyVectorEnv&) { return -1.0f; })
      .def_property_readonly("action_high", [](const PyVectorEnv&) { return 1.0f; })
      .def_property_readonly("max_episode_steps", [](const PyVectorEnv& e) { return e.config().env().max_steps(); })
      .def_property_readonly("dt_s", [](const PyVectorEnv& e) { return e.config().env().dt_s(); })
      .def_property_readonly("scenario", [](const PyVectorEnv& e) { return e.config().scenario(); })
      .def_property_readonly(
          "config_text", [](const PyVectorEnv& e) { return config::ToText(e.config()); },
          "the resolved configuration, protobuf text format")
      .def("__repr__", [](const PyVectorEnv& e) {
        return "<dtd3.VectorEnv " + e.config().scenario() + " num_envs=" + std::to_string(e.num_envs()) +
               " obs_dim=" + std::to_string(e.obs_dim()) + ">";
      });

  py::class_<PyPolicy, std::shared_ptr<PyPolicy>>(
      m, "Policy", "a trained checkpoint (dtd3.load_policy) or a planner (dtd3.planner): policy(obs[, env]) -> actions")
      .def("__call__", &PyPolicy::Call, py::arg("obs"), py::arg("env") = nullptr,
           "actions [n, 2] for obs [n, D]. With env (the VectorEnv that made obs): row i is copy i and per-copy "
           "state (planners, a perception front end) follows the env's episodes; required for those.")
      .def_property_readonly("name", &PyPolicy::name, "agent kind (e.g. DYNAMIC_TD3) or planner name")
      .def_property_readonly("needs_env", &PyPolicy::needs_env)
      .def_property_readonly("state_dim", &PyPolicy::state_dim, "the network's input size (0 for planners)")
      .def_property_readonly("checkpoint",
                             [](const PyPolicy& p) { return p.checkpoint() ? p.checkpoint()->dir() : std::string(); })
      .def_property_readonly("updates",
                             [](const PyPolicy& p) { return p.checkpoint() ? p.checkpoint()->updates() : int64_t{0}; })
      .def("__repr__", [](const PyPolicy& p) { return "<dtd3.Policy " + p.name() + ">"; });

  m.def(
      "make_env",
      [](const std::string& config, int num_envs, uint64_t seed, const py::object& overrides) {
        if (num_envs <= 0) throw py::value_error("num_envs (" + std::to_string(num_envs) + ") must be > 0");
        return std::make_unique<PyVectorEnv>(LoadScenarioConfig(config, Overrides(overrides)), num_envs, seed);
      },
      py::arg("config") = "", py::arg("num_envs") = 1, py::arg("seed") = 0, py::arg("overrides") = py::none(),
      "make_env(config='', num_envs=1, seed=0, overrides=None) -> VectorEnv. config: a scenario (s1d1, s3d2, "
      "s3d3, s3d4, s3d5, s3d5_noisy) or a .textproto path ('' = the defaults); overrides: {'env.dynamic_obstacles': "
      "4} or ['env.dynamic_obstacles=4'], as the CLI's --set. Bad input raises dtd3.ConfigError naming the field.");
  m.def(
      "load_policy",
      [](const std::string& checkpoint, const py::object& overrides) {
        return PyPolicy::FromCheckpoint(checkpoint, Overrides(overrides));
      },
      py::arg("checkpoint"), py::arg("overrides") = py::none(),
      "load_policy(checkpoint_dir, overrides=None) -> Policy: the actor, its normaliser and its perception "
      "settings from the checkpoint (as dtd3 eval --checkpoint).");
  m.def("planner", &PyPolicy::Planner, py::arg("name"), "planner('apf' | 'mpc' | 'mpc-oracle') -> Policy");
  m.def("evaluate", &Evaluate, py::arg("policy"), py::arg("scenario") = "", py::arg("episodes") = py::none(),
        py::arg("seed") = py::none(), py::arg("num_envs") = py::none(), py::arg("overrides") = py::none(),
        py::arg("return_episodes") = false,
        "evaluate(policy, scenario='', episodes=None, seed=None, num_envs=None, overrides=None, "
        "return_episodes=False) -> dict: dtd3 eval's report (Table I metrics) for the same arguments; the defaults "
        "are the configuration's eval.*. policy: a Policy, 'apf' / 'mpc' / 'mpc-oracle', or a callable obs [n, D] "
        "-> actions [n, 2] (a stateless policy). return_episodes adds one dict per episode.");
  m.def(
      "plot_lines",
      [](const std::string& path, const py::list& series, const std::string& title, const std::string& x_label,
         const std::string& y_label, const py::object& y_range) {
        plot::LineChart chart;
        chart.title = title;
        chart.x_label = x_label;
        chart.y_label = y_label;
        for (const auto& item : series) {
          const py::dict d = item.cast<py::dict>();
          plot::LineSeries line;
          line.label = d.contains("label") ? d["label"].cast<std::string>() : "";
          line.x = d["x"].cast<std::vector<double>>();
          line.y = d["y"].cast<std::vector<double>>();
          if (d.contains("band_low")) line.band_low = d["band_low"].cast<std::vector<double>>();
          if (d.contains("band_high")) line.band_high = d["band_high"].cast<std::vector<double>>();
          if (line.x.size() != line.y.size() || line.band_low.size() != line.band_high.size() ||
              (!line.band_low.empty() && line.band_low.size() != line.x.size())) {
            throw py::value_error("plot_lines: series '" + line.label +
                                  "': x, y (and band_low, band_high) differ in length");
          }
          chart.series.push_back(std::move(line));
        }
        if (!y_range.is_none()) {
          const auto r = y_range.cast<std::pair<double, double>>();
          chart.fixed_y = true;
          chart.y_min = r.first;
          chart.y_max = r.second;
        }
        plot::WriteLineChartPng(chart, path);
      },
      py::arg("path"), py::arg("series"), py::arg("title") = "", py::arg("x_label") = "", py::arg("y_label") = "",
      py::arg("y_range") = py::none(),
      "plot_lines(path, [{'label', 'x', 'y', optional 'band_low', 'band_high'}, ...], title, x_label, y_label, "
      "y_range=None): a PNG line chart (the project's Cairo charts: no matplotlib needed)");
  m.def(
      "evaluation_seed", [](uint64_t seed, uint64_t episode) { return env::MixSeed(seed, episode); }, py::arg("seed"),
      py::arg("episode"), "the seed dtd3 eval --seed SEED plays episode EPISODE from");
}
