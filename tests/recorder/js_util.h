#pragma once
// Runs the independent MCAP reader (js/check.js, Node.js + @mcap/core +
// @foxglove/omgidl-serialization) and returns its JSON report.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#ifndef AAR_JS_DIR
#error "AAR_JS_DIR must point at the folder holding check.js and its node_modules"
#endif

namespace aar::test {

/// mode: "indexed" or "stream". `log` receives the reader's console output.
inline nlohmann::json run_js_reader(const std::string& mode, const std::string& file, const std::string& extra = "",
                                    std::string* log = nullptr) {
  const std::string out = file + "." + mode + ".json";
  const std::string cmd = std::string("cd '") + AAR_JS_DIR + "' && node check.js " + mode + " '" + file + "' '" + out +
                          "' " + extra + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run: " + cmd);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  const int st = pclose(p);
  if (log) *log = text;
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
    throw std::runtime_error("independent reader failed (" + cmd + "):\n" + text);
  std::ifstream f(out);
  return nlohmann::json::parse(f);
}

}  // namespace aar::test
