// dtd3.VectorEnv: K simulator copies (env::VecEnv) behind Gymnasium's
// vector API, as numpy float32 arrays.
//
// reset(seed=None, options=None) -> (obs, info); step(actions) -> (obs,
// reward, terminated, truncated, info). Autoreset in the same step, as
// Gymnasium 0.29's vector environments do: a copy whose episode ended returns
// the first observation of its next episode, and the ended episode's last
// observation is info["final_observation"] (row i valid where
// info["_final_observation"][i]). info["cost"] is the step's safety cost,
// info["outcome"] its outcome code (dtd3.OUTCOMES names them), and
// info["episode"] the ended episodes' metrics (the Table I fields, valid
// where info["_episode"]). Every array is written in place by the
// simulator, with no copy between the simulator and numpy; actions that
// are C-contiguous float32 are read without a copy too. The GIL is released
// while the copies step. Not thread-safe (one object, one thread at a time).
#ifndef DTD3_PYTHON_PY_VECTOR_ENV_H_
#define DTD3_PYTHON_PY_VECTOR_ENV_H_

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "common/env/vec_env.h"
#include "idl/config.pb.h"

namespace dtd3::python {

namespace py = pybind11;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

class PyVectorEnv {
 public:
  PyVectorEnv(config::Config config, int num_envs, uint64_t seed);

  // seed: restart the MixSeed rule from it. options["episode_seeds"]: K
  // seeds, copy i's first episode played from seeds[i] itself
  // (VecEnv::ResetCopy; dtd3.evaluation_seed gives an evaluation's).
  py::tuple Reset(std::optional<uint64_t> seed, const py::object& options);
  // actions: [K, 2] (or K * 2 values) in [-1, 1], finite.
  py::tuple Step(const FloatArray& actions);

  int num_envs() const { return vec_.size(); }
  int obs_dim() const { return vec_.obs_dim(); }
  const config::Config& config() const { return config_; }
  const env::VecEnv& vec() const { return vec_; }
  // Distinct for every VectorEnv of the process (a policy binds to one).
  uint64_t serial() const { return serial_; }
  // Changes whenever copy i starts an episode (reset or autoreset).
  uint64_t episode_serial(int i) const { return episode_serial_[i]; }
  bool was_reset() const { return was_reset_; }

 private:
  config::Config config_;
  env::VecEnv vec_;
  uint64_t serial_;
  std::vector<uint64_t> episode_serial_;
  bool was_reset_ = false;
  std::vector<env::StepResult> results_;
  std::vector<env::EpisodeMetrics> metrics_;
};

}  // namespace dtd3::python

#endif  // DTD3_PYTHON_PY_VECTOR_ENV_H_
