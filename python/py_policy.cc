#include "python/py_policy.h"

#include <numeric>

#include "common/config/config.h"
#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "common/nn/policy.h"
#include "common/planners/apf_planner.h"
#include "common/planners/mpc_planner.h"
#include "common/policy/state_dim.h"

namespace dtd3::python {
namespace {

[[noreturn]] void Raise(const util::Status& status) {
  if (status.code() == util::StatusCode::kNotFound) {
    PyErr_SetString(PyExc_FileNotFoundError, status.message().c_str());
    throw py::error_already_set();
  }
  throw py::value_error(status.message());
}

template <typename T>
T OrRaise(util::StatusOr<T> result) {
  if (!result.ok()) Raise(result.status());
  return std::move(result).value();
}

}  // namespace

std::shared_ptr<PyPolicy> PyPolicy::FromCheckpoint(const std::string& dir, const std::vector<std::string>& overrides) {
  nn::SetTorchThreads(1);  // as dtd3 eval: the same kernels, the same actions
  auto p = std::make_shared<PyPolicy>();
  p->checkpoint_ = std::make_shared<learner::CheckpointPolicy>(OrRaise(learner::CheckpointPolicy::Load(dir)));
  p->overrides_ = overrides;
  config::Config config = config::LoadConfig("", {});
  OrRaise(p->checkpoint_->AdoptPolicyInput(overrides, &config));  // checks the overrides now
  p->needs_env_ = !policy::PolicyStateLayoutFor(config).raw();
  // A raw policy is also callable without an env; a front end is built per bound env only.
  if (!p->needs_env_) p->free_ = p->Build(&config, overrides, 1);
  return p;
}

std::shared_ptr<PyPolicy> PyPolicy::Planner(const std::string& name) {
  if (name != "apf" && name != "mpc" && name != "mpc-oracle") {
    throw py::value_error("planner '" + name + "' is not one of apf, mpc, mpc-oracle");
  }
  auto p = std::make_shared<PyPolicy>();
  p->planner_ = name;
  return p;
}

std::unique_ptr<policy::BatchPolicy> PyPolicy::Build(config::Config* config, const std::vector<std::string>& overrides,
                                                     int copies) const {
  if (planner_ == "apf") return std::make_unique<planners::ApfPlanner>(config->env());
  if (!planner_.empty()) {
    return std::make_unique<planners::MpcPlanner>(
        config->env(), config->mpc(),
        planner_ == "mpc" ? planners::MpcPlanner::Mode::kObservation : planners::MpcPlanner::Mode::kOracle);
  }
  const config::EnvConfig::ObservationLayout given = config->env().observation();
  OrRaise(checkpoint_->AdoptPolicyInput(overrides, config));
  if (config->env().observation() != given) {
    throw py::value_error("checkpoint " + checkpoint_->dir() + " was trained on env.observation " +
                          config::EnvConfig::ObservationLayout_Name(config->env().observation()) +
                          ", but the environment gives " + config::EnvConfig::ObservationLayout_Name(given) +
                          ": make the env with overrides={'env.observation': '" +
                          config::EnvConfig::ObservationLayout_Name(config->env().observation()) + "'}");
  }
  return OrRaise(checkpoint_->MakePolicy(*config, copies));
}

std::string PyPolicy::name() const { return planner_.empty() ? checkpoint_->kind() : planner_; }

int PyPolicy::state_dim() const { return checkpoint_ ? checkpoint_->network().obs_dim() : 0; }

FloatArray PyPolicy::Call(const FloatArray& obs, PyVectorEnv* env) {
  if (obs.ndim() != 2) throw py::value_error("obs must be 2-D [n, obs_dim], got " + std::to_string(obs.ndim()) + "-D");
  const int n = static_cast<int>(obs.shape(0)), d = static_cast<int>(obs.shape(1));
  FloatArray actions({n, env::kActDim});
  if (env == nullptr) {
    if (needs_env_) {
      throw py::value_error("policy " + name() +
                            " keeps state per environment copy (a planner, or a perception front end that follows "
                            "each copy's tracks): call it as policy(obs, env) with the dtd3.VectorEnv that made obs");
    }
    if (d != free_->obs_dim()) {
      throw py::value_error("obs has " + std::to_string(d) + " columns, the policy takes " +
                            std::to_string(free_->obs_dim()));
    }
    py::gil_scoped_release release;
    free_->Act(obs.data(), n, actions.mutable_data());
    return actions;
  }
  if (!env->was_reset()) throw std::runtime_error("policy: the env has not been reset");
  const int k = env->num_envs();
  if (n != k || d != env->obs_dim()) {
    throw py::value_error("obs has shape (" + std::to_string(n) + ", " + std::to_string(d) + "), the env gives (" +
                          std::to_string(k) + ", " + std::to_string(env->obs_dim()) + ")");
  }
  if (env->serial() != bound_serial_) {
    config::Config config = env->config();
    bound_ = Build(&config, overrides_, k);
    bound_serial_ = env->serial();
    seen_episode_.assign(k, 0);
    frames_.assign(k, nullptr);
    copies_.resize(k);
    std::iota(copies_.begin(), copies_.end(), 0);
    for (int i = 0; i < k; ++i) seen_episode_[i] = env->episode_serial(i) - 1;  // every copy starts
  }
  py::gil_scoped_release release;
  for (int i = 0; i < k; ++i) {
    if (env->episode_serial(i) != seen_episode_[i]) {
      bound_->BeginEpisode(i);
      seen_episode_[i] = env->episode_serial(i);
    }
    frames_[i] = &env->vec().env(i).sensor();
  }
  bound_->AttachGroundTruth(&env->vec().env(0), k);
  bound_->ObserveSensorFrames(frames_.data(), k);
  bound_->ActCopies(obs.data(), copies_.data(), k, actions.mutable_data());
  return actions;
}

}  // namespace dtd3::python
