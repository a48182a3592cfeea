#include "common/util/logging.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <vector>

namespace dtd3::util {

void SetupLogging(const std::string& role, int id, const std::string& run_dir) {
  const std::string name = role + "-" + std::to_string(id);
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  if (!run_dir.empty()) {
    const std::filesystem::path dir = std::filesystem::path(run_dir) / "logs";
    std::filesystem::create_directories(dir);
    sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>((dir / (name + ".log")).string()));
  }
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e [%n] %^%l%$ %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

bool RateLimitedLog::ShouldLog(uint64_t* suppressed) {
  const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (now - last_s_ < period_s_) {
    ++suppressed_;
    return false;
  }
  last_s_ = now;
  *suppressed = suppressed_;
  suppressed_ = 0;
  return true;
}

}  // namespace dtd3::util
