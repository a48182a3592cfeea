#include "python/scenario_config.h"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "app/experiment/plan.h"
#include "common/config/config.h"

namespace dtd3::python {

std::string ScenarioConfigDir() {
  const char* dir = std::getenv("DTD3_CONFIG_DIR");
  return dir != nullptr && *dir != '\0' ? dir : DTD3_DEFAULT_CONFIG_DIR;
}

config::Config LoadScenarioConfig(const std::string& config_or_scenario, const std::vector<std::string>& overrides) {
  if (config_or_scenario.empty()) return config::LoadConfig("", overrides);  // the defaults
  if (config_or_scenario.find('/') != std::string::npos ||
      (config_or_scenario.size() > 10 &&
       config_or_scenario.compare(config_or_scenario.size() - 10, 10, ".textproto") == 0)) {
    return config::LoadConfig(config_or_scenario, overrides);
  }
  if (config_or_scenario == "mixture") {
    throw config::ConfigError(
        "scenario 'mixture' is the actors' training mix of the five scenarios, not one environment: name one of "
        "them");
  }
  app::experiment::Scenario scenario;
  try {
    scenario = app::experiment::ScenarioNamed(config_or_scenario, ScenarioConfigDir());
  } catch (const std::invalid_argument&) {
    throw config::ConfigError("scenario '" + config_or_scenario +
                              "' is neither a configuration file nor one of s1d1, s3d2, s3d3, s3d4, s3d5, "
                              "s3d5_noisy");
  }
  if (!std::filesystem::exists(scenario.config)) {
    throw config::ConfigError("scenario " + config_or_scenario + ": no file " + scenario.config +
                              " (set DTD3_CONFIG_DIR to the folder of the scenario files)");
  }
  std::vector<std::string> all = scenario.settings;
  all.insert(all.end(), overrides.begin(), overrides.end());
  return config::LoadConfig(scenario.config, all);
}

}  // namespace dtd3::python
