// The configuration a Python call names: a scenario ("s3d5", "s3d5_noisy",
// the names `dtd3 experiment --scenarios` takes) or the path of a
// .textproto file, then `--set`-style overrides, resolved and validated as
// the CLI does (config::LoadConfig). Scenario files are read from
// $DTD3_CONFIG_DIR, else from the source tree's deploy/configs the module
// was built from.
#ifndef DTD3_PYTHON_SCENARIO_CONFIG_H_
#define DTD3_PYTHON_SCENARIO_CONFIG_H_

#include <string>
#include <vector>

#include "idl/config.pb.h"

namespace dtd3::python {

// Throws config::ConfigError naming the field ("env.dt_s (-1) must be > 0")
// or the unknown scenario.
config::Config LoadScenarioConfig(const std::string& config_or_scenario, const std::vector<std::string>& overrides);

// Where scenario files are looked up.
std::string ScenarioConfigDir();

}  // namespace dtd3::python

#endif  // DTD3_PYTHON_SCENARIO_CONFIG_H_
