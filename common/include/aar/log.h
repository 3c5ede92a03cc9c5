#pragma once
// Logging: spdlog to the console (stderr) and to <run_dir>/<name>.log.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <string>

namespace aar {

/// A logger named `name` writing to stderr and, when run_dir is not empty, to
/// run_dir/<name>.log (created with its folders). Pattern: wall time, name, level.
std::shared_ptr<spdlog::logger> make_logger(const std::string& name, const std::filesystem::path& run_dir,
                                            bool quiet_console = false);

}  // namespace aar
