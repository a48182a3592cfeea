#include "python/py_vector_env.h"

#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <string>

#include "common/env/types.h"

namespace dtd3::python {
namespace {

std::atomic<uint64_t> next_serial{1};

std::string Shape(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

template <typename T>
py::array_t<T> Zeros(py::ssize_t n) {
  py::array_t<T> a(n);
  std::memset(a.mutable_data(), 0, sizeof(T) * n);
  return a;
}

}  // namespace

PyVectorEnv::PyVectorEnv(config::Config config, int num_envs, uint64_t seed)
    : config_(std::move(config)),
      vec_(config_.env(), num_envs, seed),
      serial_(next_serial++),
      episode_serial_(num_envs, 0),
      results_(num_envs),
      metrics_(num_envs) {}

py::tuple PyVectorEnv::Reset(std::optional<uint64_t> seed, const py::object& options) {
  const int k = num_envs();
  std::vector<uint64_t> episode_seeds;
  if (!options.is_none()) {
    for (const auto& item : options.cast<py::dict>()) {
      const std::string key = py::str(item.first);
      if (key != "episode_seeds") {
        throw py::value_error("reset: options['" + key + "'] is not an option (known: episode_seeds)");
      }
      episode_seeds = item.second.cast<std::vector<uint64_t>>();
      if (static_cast<int>(episode_seeds.size()) != k) {
        throw py::value_error("reset: options['episode_seeds'] has " + std::to_string(episode_seeds.size()) +
                              " seeds, expected num_envs = " + std::to_string(k));
      }
    }
  }
  if (seed.has_value()) vec_.set_seed(*seed);
  py::array_t<float> obs({k, obs_dim()});
  float* o = obs.mutable_data();
  vec_.Reset(o);
  for (int i = 0; i < static_cast<int>(episode_seeds.size()); ++i)
    vec_.ResetCopy(i, episode_seeds[i], o + i * obs_dim());
  for (uint64_t& s : episode_serial_) ++s;
  was_reset_ = true;
  return py::make_tuple(obs, py::dict());
}

py::tuple PyVectorEnv::Step(const FloatArray& actions) {
  if (!was_reset_) throw std::runtime_error("step: call reset() before the first step()");
  const int k = num_envs(), d = obs_dim();
  const bool shape_ok = (actions.ndim() == 2 && actions.shape(0) == k && actions.shape(1) == env::kActDim) ||
                        (actions.ndim() == 1 && actions.shape(0) == k * env::kActDim);
  if (!shape_ok) {
    throw py::value_error("step: actions has shape " + Shape(actions) + ", expected (" + std::to_string(k) + ", " +
                          std::to_string(env::kActDim) + ") (num_envs, act_dim)");
  }
  const float* a = actions.data();
  for (int j = 0; j < k * env::kActDim; ++j) {
    if (!std::isfinite(a[j])) {
      throw py::value_error("step: actions[" + std::to_string(j / env::kActDim) + "][" +
                            std::to_string(j % env::kActDim) + "] (" + std::to_string(a[j]) + ") must be finite");
    }
  }
  py::array_t<float> obs({k, d}), final_obs({k, d});
  std::memset(final_obs.mutable_data(), 0, sizeof(float) * k * d);
  {
    py::gil_scoped_release release;
    vec_.Step(a, obs.mutable_data(), final_obs.mutable_data(), results_.data(), metrics_.data());
  }
  auto reward = Zeros<float>(k), cost = Zeros<float>(k);
  auto terminated = Zeros<bool>(k), truncated = Zeros<bool>(k), done = Zeros<bool>(k);
  auto outcome = Zeros<int8_t>(k), ep_outcome = Zeros<int8_t>(k);
  auto steps = Zeros<int32_t>(k);
  auto flight = Zeros<double>(k), trajectory = Zeros<double>(k), energy = Zeros<double>(k);
  auto ep_cost = Zeros<double>(k), ep_return = Zeros<double>(k), gap = Zeros<double>(k);
  for (int i = 0; i < k; ++i) {
    const env::StepResult& r = results_[i];
    reward.mutable_at(i) = r.reward;
    cost.mutable_at(i) = r.cost;
    terminated.mutable_at(i) = r.terminated;
    truncated.mutable_at(i) = r.truncated;
    outcome.mutable_at(i) = static_cast<int8_t>(r.outcome);
    if (!r.terminated && !r.truncated) continue;
    ++episode_serial_[i];
    done.mutable_at(i) = true;
    const env::EpisodeMetrics& m = metrics_[i];
    ep_outcome.mutable_at(i) = static_cast<int8_t>(m.outcome);
    steps.mutable_at(i) = m.steps;
    flight.mutable_at(i) = m.flight_time_s;
    trajectory.mutable_at(i) = m.trajectory_m;
    energy.mutable_at(i) = m.energy;
    ep_cost.mutable_at(i) = m.episode_cost;
    ep_return.mutable_at(i) = m.episode_return;
    gap.mutable_at(i) = m.min_gap_m;
  }
  py::dict episode;
  episode["outcome"] = ep_outcome;
  episode["steps"] = steps;
  episode["flight_time_s"] = flight;
  episode["trajectory_m"] = trajectory;
  episode["energy"] = energy;
  episode["cost"] = ep_cost;
  episode["return"] = ep_return;
  episode["min_gap_m"] = gap;
  py::dict info;
  info["cost"] = cost;
  info["outcome"] = outcome;
  info["final_observation"] = final_obs;
  info["_final_observation"] = done;
  info["episode"] = episode;
  info["_episode"] = done;
  return py::make_tuple(obs, reward, terminated, truncated, info);
}

}  // namespace dtd3::python
