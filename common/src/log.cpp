#include "aar/log.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

namespace aar {

std::shared_ptr<spdlog::logger> make_logger(const std::string& name, const std::filesystem::path& run_dir,
                                            bool quiet_console) {
  std::vector<spdlog::sink_ptr> sinks;
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  console->set_level(quiet_console ? spdlog::level::warn : spdlog::level::info);
  sinks.push_back(console);
  if (!run_dir.empty()) {
    std::filesystem::create_directories(run_dir);
    auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>((run_dir / (name + ".log")).string(), true);
    file->set_level(spdlog::level::debug);
    sinks.push_back(file);
  }
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  logger->set_pattern("%H:%M:%S.%e [%n] %^%l%$: %v");
  logger->set_level(spdlog::level::debug);
  logger->flush_on(spdlog::level::info);
  return logger;
}

}  // namespace aar
