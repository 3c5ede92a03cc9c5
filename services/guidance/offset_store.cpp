#include "offset_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace aar::guidance {

namespace {

using nlohmann::json;
constexpr const char* kFormat = "aarsim-learned-offsets-1";

class FileLock {
 public:
  explicit FileLock(const std::filesystem::path& file) {
    const std::string p = file.string() + ".lock";
    fd_ = ::open(p.c_str(), O_CREAT | O_RDWR, 0644);
    if (fd_ < 0) throw std::runtime_error("learned offsets: cannot open lock file " + p);
    if (::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      throw std::runtime_error("learned offsets: cannot lock " + p);
    }
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d vec(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error(what + " must be [x, y, z]");
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

json read_doc(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return json{{"format", kFormat}, {"entries", json::array()}};
  json doc;
  try {
    in >> doc;
  } catch (const std::exception& e) {
    throw std::runtime_error("learned offsets " + file.string() + ": not valid JSON (" + e.what() +
                             "); delete it or point receivers[].guidance.store_path elsewhere");
  }
  if (!doc.is_object() || doc.value("format", "") != kFormat || !doc.contains("entries") ||
      !doc["entries"].is_array())
    throw std::runtime_error("learned offsets " + file.string() + ": not a store of format " +
                             kFormat);
  return doc;
}

StoredOffsets from_json(const json& j, const std::filesystem::path& file) {
  try {
    StoredOffsets e;
    e.receiver_id = j.at("receiver_id").get<uint16_t>();
    e.drogue_id = j.value("drogue_id", uint16_t{0});
    e.strategy = j.value("strategy", 0);
    e.speed_mps = j.at("speed_mps").get<double>();
    e.density_kgpm3 = j.at("density_kgpm3").get<double>();
    e.altitude_m = j.value("altitude_m", 0.0);
    e.r_bow = vec(j.at("r_bow"), "r_bow");
    e.r_off = vec(j.at("r_off"), "r_off");
    e.learned_attempts = j.value("learned_attempts", 0);
    e.run = j.value("run", "");
    if (!(e.speed_mps > 0) || !(e.density_kgpm3 > 0) || !e.r_bow.allFinite() || !e.r_off.allFinite())
      throw std::runtime_error("condition or offsets out of range");
    return e;
  } catch (const std::exception& ex) {
    throw std::runtime_error("learned offsets " + file.string() + ": bad entry: " + ex.what());
  }
}

}  // namespace

std::optional<StoredOffsets> load_offsets(const std::filesystem::path& file, uint16_t receiver_id) {
  if (!std::filesystem::exists(file)) return std::nullopt;
  FileLock lock(file);
  const json doc = read_doc(file);
  const auto& entries = doc["entries"];
  if (entries.empty()) return std::nullopt;
  for (const auto& j : entries)
    if (j.value("receiver_id", -1) == receiver_id) return from_json(j, file);
  return from_json(entries.back(), file);
}

void save_offsets(const std::filesystem::path& file, const StoredOffsets& e) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  FileLock lock(file);
  json doc = read_doc(file);
  json entry = {{"receiver_id", e.receiver_id},   {"drogue_id", e.drogue_id},
                {"strategy", e.strategy},         {"speed_mps", e.speed_mps},
                {"density_kgpm3", e.density_kgpm3}, {"altitude_m", e.altitude_m},
                {"r_bow", vec(e.r_bow)},          {"r_off", vec(e.r_off)},
                {"learned_attempts", e.learned_attempts}, {"run", e.run}};
  auto& entries = doc["entries"];
  bool replaced = false;
  for (auto& j : entries)
    if (j.value("receiver_id", -1) == e.receiver_id) {
      j = entry;
      replaced = true;
    }
  if (!replaced) entries.push_back(entry);
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("learned offsets: cannot write " + tmp.string());
    out << doc.dump(2) << "\n";
    if (!out) throw std::runtime_error("learned offsets: write failed for " + tmp.string());
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace aar::guidance
