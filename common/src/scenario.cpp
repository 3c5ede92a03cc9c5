#include "aar/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "aar/schema.h"

namespace aar {

namespace {

using schema::Param;
using schema::Type;

std::string join_path(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

std::string parent_of(const std::string& spec_path) {
  auto pos = spec_path.rfind('.');
  return pos == std::string::npos ? std::string() : spec_path.substr(0, pos);
}
std::string leaf_of(const std::string& spec_path) {
  auto pos = spec_path.rfind('.');
  return pos == std::string::npos ? spec_path : spec_path.substr(pos + 1);
}

const char* type_name(Type t) {
  switch (t) {
    case Type::Section: return "a map of keys";
    case Type::List: return "a list of maps";
    case Type::Float: return "a number";
    case Type::Int: return "an integer";
    case Type::Bool: return "true or false";
    case Type::String: return "a string";
    case Type::Vec3: return "a list of three numbers";
    case Type::FloatList: return "a list of numbers";
    case Type::Seed: return "an unsigned 64-bit integer";
    case Type::Mapping: return "a map of names to values";
  }
  return "?";
}

class Validator {
 public:
  explicit Validator(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError(origin_ + ": key '" + key + "': " + what);
  }

  std::string line_of(const YAML::Node& n) const {
    auto m = n.Mark();
    if (m.line < 0) return "";
    return " (line " + std::to_string(m.line + 1) + ")";
  }

  std::vector<std::string> children_of(const std::string& spec_prefix) const {
    std::vector<std::string> out;
    for (const auto& p : schema::all())
      if (parent_of(p.path) == spec_prefix) out.push_back(leaf_of(p.path));
    return out;
  }

  void check_map(const YAML::Node& map, const std::string& spec_prefix, const std::string& actual) const {
    if (!map.IsMap()) fail(actual.empty() ? "(top level)" : actual, "must be a map of keys" + line_of(map));
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      const std::string apath = join_path(actual, key);
      if (!seen.insert(key).second) fail(apath, "appears twice" + line_of(it->first) + "; keep one");
      const std::string spath = join_path(spec_prefix, key);
      const Param* p = schema::find(spath);
      if (!p) {
        std::string known;
        for (const auto& c : children_of(spec_prefix)) known += (known.empty() ? "" : ", ") + c;
        fail(apath, "unknown key" + line_of(it->first) + "; known keys here: " + known);
      }
      check_value(it->second, *p, apath);
    }
  }

  double number(const YAML::Node& n, const std::string& apath, const Param& p) const {
    if (!n.IsScalar()) fail(apath, std::string("must be ") + type_name(p.type) + line_of(n));
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(apath, std::string("must be ") + type_name(p.type) + ", not '" + n.Scalar() + "'" + line_of(n));
    }
    if (!std::isfinite(v)) fail(apath, "must be finite" + line_of(n));
    if (v < p.min || v > p.max) {
      std::ostringstream os;
      os << "value " << v << " is outside [" << p.min << ", " << p.max << "]" << (p.unit.empty() ? "" : " " + p.unit)
         << line_of(n);
      fail(apath, os.str());
    }
    return v;
  }

  void check_value(const YAML::Node& n, const Param& p, const std::string& apath) const {
    switch (p.type) {
      case Type::Section:
        check_map(n, p.path, apath);
        break;
      case Type::List: {
        if (!n.IsSequence()) fail(apath, std::string("must be ") + type_name(p.type) + line_of(n));
        for (size_t i = 0; i < n.size(); ++i)
          check_map(n[i], p.path + "[]", apath + "[" + std::to_string(i) + "]");
        break;
      }
      case Type::Float:
        number(n, apath, p);
        break;
      case Type::Int: {
        double v = number(n, apath, p);
        if (std::floor(v) != v) fail(apath, "must be an integer" + line_of(n));
        break;
      }
      case Type::Bool:
        try {
          (void)n.as<bool>();
        } catch (const YAML::Exception&) {
          fail(apath, "must be true or false" + line_of(n));
        }
        break;
      case Type::String: {
        if (!n.IsScalar()) fail(apath, "must be a string" + line_of(n));
        if (!p.choices.empty() &&
            std::find(p.choices.begin(), p.choices.end(), n.Scalar()) == p.choices.end()) {
          std::string c;
          for (const auto& s : p.choices) c += (c.empty() ? "" : ", ") + s;
          fail(apath, "'" + n.Scalar() + "' is not one of: " + c + line_of(n));
        }
        break;
      }
      case Type::Vec3:
      case Type::FloatList: {
        if (!n.IsSequence() || (p.type == Type::Vec3 && n.size() != 3))
          fail(apath, std::string("must be ") + type_name(p.type) + line_of(n));
        for (size_t i = 0; i < n.size(); ++i) number(n[i], apath + "[" + std::to_string(i) + "]", p);
        break;
      }
      case Type::Seed:
        try {
          (void)n.as<uint64_t>();
        } catch (const YAML::Exception&) {
          fail(apath, "must be an unsigned 64-bit integer" + line_of(n));
        }
        break;
      case Type::Mapping: {
        // Free names (an FMU's variables), each to one scalar; what the names and values
        // mean is checked by the participant that reads them (aar-scenario --wiring).
        if (!n.IsMap()) fail(apath, std::string("must be ") + type_name(p.type) + line_of(n));
        std::set<std::string> seen;
        for (auto it = n.begin(); it != n.end(); ++it) {
          if (!it->first.IsScalar() || it->first.Scalar().empty()) fail(apath, "names must be non-empty strings" + line_of(it->first));
          const std::string name = it->first.Scalar();
          if (!seen.insert(name).second) fail(apath + "." + name, "appears twice" + line_of(it->first) + "; keep one");
          if (!it->second.IsScalar() || it->second.Scalar().empty())
            fail(apath + "." + name, "must be a single value (a number, true/false or a string)" + line_of(it->second));
        }
        break;
      }
    }
  }

  // Fill defaults and seeds below a map whose spec prefix is given.
  void fill(YAML::Node map, const std::string& spec_prefix, const std::string& actual, uint64_t master) const {
    for (const auto& p : schema::all()) {
      if (parent_of(p.path) != spec_prefix) continue;
      const std::string key = leaf_of(p.path);
      const std::string apath = join_path(actual, key);
      if (!map[key]) {
        if (p.type == Type::Seed && p.default_value.empty()) {
          map[key] = derive_seed(master, apath);
        } else if (p.type == Type::Section) {
          if (p.optional) continue;
          map[key] = YAML::Node(YAML::NodeType::Map);
        } else if (!p.default_value.empty()) {
          map[key] = YAML::Load(p.default_value);
        } else if (p.optional) {
          continue;
        } else {
          fail(apath, "missing (required: " + p.doc + ")");
        }
      }
      if (p.type == Type::Section) fill(map[key], p.path, apath, master);
      if (p.type == Type::List) {
        YAML::Node list = map[key];
        for (size_t i = 0; i < list.size(); ++i)
          fill(list[i], p.path + "[]", apath + "[" + std::to_string(i) + "]", master);
      }
    }
  }

 private:
  std::string origin_;
};

// "a.b[2].c" -> {"a", "b", "[2]", "c"}
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (size_t i = 0; i < path.size(); ++i) {
    char c = path[i];
    if (c == '.') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (c == '[') {
      if (!cur.empty()) out.push_back(cur);
      cur = "[";
    } else if (c == ']') {
      cur += ']';
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

}  // namespace

uint64_t derive_seed(uint64_t master, const std::string& stream) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : stream) {
    h ^= c;
    h *= 1099511628211ull;
  }
  uint64_t z = master ^ h;
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

Scenario Scenario::load(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ScenarioError(path + ": cannot open the scenario file (does it exist?)");
  std::stringstream ss;
  ss << f.rdbuf();
  Scenario s = parse(ss.str(), path);
  // FMU paths are relative to the scenario file; the effective scenario (written into the
  // run folder) holds them absolute.
  const auto base = std::filesystem::absolute(std::filesystem::path(path)).parent_path();
  const YAML::Node& root = s.root_;
  for (size_t i = 0; i < root["receivers"].size(); ++i)
    for (const auto& place : schema::fmu_places()) {
      const YAML::Node sec = root["receivers"][i][place];  // const lookups: nothing is inserted
      if (!sec || !sec["fmu"]) continue;
      const std::filesystem::path p = sec["fmu"].as<std::string>();
      if (p.is_relative()) s.root_["receivers"][i][place]["fmu"] = (base / p).lexically_normal().string();
    }
  return s;
}

Scenario Scenario::parse(const std::string& text, const std::string& origin) {
  Scenario s;
  s.origin_ = origin;
  try {
    s.root_ = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(origin + ": not valid YAML: " + e.what());
  }
  if (!s.root_ || s.root_.IsNull()) s.root_ = YAML::Node(YAML::NodeType::Map);
  Validator v(origin);
  v.check_map(s.root_, "", "");
  const uint64_t master = s.root_["seed"] ? s.root_["seed"].as<uint64_t>() : 1;
  v.fill(s.root_, "", "", master);

  // Cross-field checks.
  std::set<int> drogues;
  for (size_t i = 0; i < s.root_["tanker"]["drogues"].size(); ++i) {
    int id = s.root_["tanker"]["drogues"][i]["id"].as<int>();
    if (!drogues.insert(id).second)
      v.fail("tanker.drogues[" + std::to_string(i) + "].id", "drogue id " + std::to_string(id) + " appears twice");
  }
  std::set<int> receivers, used_drogues;
  for (size_t i = 0; i < s.root_["receivers"].size(); ++i) {
    const auto r = s.root_["receivers"][i];
    const std::string k = "receivers[" + std::to_string(i) + "]";
    int id = r["id"].as<int>();
    if (!receivers.insert(id).second) v.fail(k + ".id", "receiver id " + std::to_string(id) + " appears twice");
    int d = r["drogue"].as<int>();
    if (!drogues.count(d))
      v.fail(k + ".drogue", "drogue " + std::to_string(d) + " is not in tanker.drogues; add it or pick another");
    if (!used_drogues.insert(d).second)
      v.fail(k + ".drogue", "drogue " + std::to_string(d) + " already serves another receiver (one receiver per drogue)");
  }
  if (s.root_["run"]["dt_s"].as<double>() > s.root_["run"]["duration_s"].as<double>())
    v.fail("run.duration_s", "shorter than one step (run.dt_s)");
  s.build_roster();
  s.cache();
  return s;
}

namespace {

// '*' matches any run of characters (placement patterns such as "*-2").
bool glob_match(const std::string& pat, const std::string& s) {
  size_t p = 0, i = 0, star = std::string::npos, mark = 0;
  while (i < s.size()) {
    if (p < pat.size() && pat[p] == s[i]) {
      ++p, ++i;
    } else if (p < pat.size() && pat[p] == '*') {
      star = p++, mark = i;
    } else if (star != std::string::npos) {
      p = star + 1, i = ++mark;
    } else {
      return false;
    }
  }
  while (p < pat.size() && pat[p] == '*') ++p;
  return p == pat.size();
}

// deployment (schema_deployment.cpp): host of each roster entry. First place[] rule
// that matches wins; then an explicit participants[].host other than "local"; then
// default_host (or the first host). Without a deployment section nothing changes.
void place_on_hosts(const YAML::Node& root_, const std::string& origin_, std::vector<RosterEntry>& roster_) {
  const YAML::Node dep = root_["deployment"];
  if (!dep || !dep.IsMap()) return;
  const std::string where = origin_ + ": key 'deployment.";
  std::set<std::string> hosts;
  std::string first;
  for (size_t i = 0; i < dep["hosts"].size(); ++i) {
    const std::string n = dep["hosts"][i]["name"].as<std::string>();
    if (n.empty() || n == "local")
      throw ScenarioError(where + "hosts[" + std::to_string(i) + "].name': '" + n +
                          "' is reserved; give the host a name such as h1");
    if (!hosts.insert(n).second)
      throw ScenarioError(where + "hosts[" + std::to_string(i) + "].name': host '" + n + "' appears twice");
    if (first.empty()) first = n;
  }
  auto known = [&](const std::string& h, const std::string& key) {
    if (hosts.count(h)) return;
    std::string names;
    for (const auto& n : hosts) names += (names.empty() ? "" : ", ") + n;
    throw ScenarioError(where + key + "': host '" + h + "' is not in deployment.hosts (" +
                        (names.empty() ? std::string("none declared") : names) + ")");
  };
  std::string fallback = dep["default_host"].as<std::string>();
  if (fallback.empty()) fallback = first;
  else known(fallback, "default_host");
  const YAML::Node place = dep["place"];
  std::vector<bool> used(place.size(), false);
  for (auto& e : roster_) {
    bool placed = false;
    for (size_t i = 0; i < place.size() && !placed; ++i) {
      if (!glob_match(place[i]["participant"].as<std::string>(), e.name)) continue;
      const std::string h = place[i]["host"].as<std::string>();
      known(h, "place[" + std::to_string(i) + "].host");
      e.host = h;
      used[i] = placed = true;
    }
    if (placed) continue;
    if (e.host != "local" && !hosts.empty()) known(e.host, "(participants[].host of " + e.name + ")");
    if (e.host == "local" && !fallback.empty()) e.host = fallback;
  }
  for (size_t i = 0; i < place.size(); ++i)
    if (!used[i]) {
      std::string names;
      for (const auto& e : roster_) names += (names.empty() ? "" : ", ") + e.name;
      throw ScenarioError(where + "place[" + std::to_string(i) + "].participant': '" +
                          place[i]["participant"].as<std::string>() + "' matches no participant, or only ones an "
                          "earlier rule placed (roster: " + names + ")");
    }
  const std::string ds = dep["discovery_server"].as<std::string>();
  if (!ds.empty()) {
    const std::string h = ds.substr(0, ds.find(':'));
    const bool ip = !h.empty() && h.find_first_not_of("0123456789.") == std::string::npos;
    if (!ip) known(h, "discovery_server");
    if (ds.find(':') != std::string::npos) {
      const std::string port = ds.substr(ds.find(':') + 1);
      if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos || std::stol(port) > 65535)
        throw ScenarioError(where + "discovery_server': port '" + port + "' is not a UDP port (HOST[:PORT])");
    }
  }
}

}  // namespace

void Scenario::build_roster() {
  roster_.clear();
  auto add = [&](const std::string& name, const std::string& role, uint16_t vid, const std::string& host) {
    RosterEntry e;
    e.index = static_cast<uint16_t>(roster_.size());
    e.name = name;
    e.role = role;
    e.vehicle_id = vid;
    e.host = host;
    roster_.push_back(e);
  };
  if (root_["participants"]) {
    const auto ps = root_["participants"];
    bool has_master = false;
    for (size_t i = 0; i < ps.size(); ++i) has_master |= ps[i]["role"].as<std::string>() == "time_master";
    if (!has_master) add("time-master", "time_master", 0, "local");
    std::set<std::string> names;
    for (size_t i = 0; i < ps.size(); ++i) {
      const std::string n = ps[i]["name"].as<std::string>();
      if (n.empty() || n.size() > 63)
        throw ScenarioError(origin_ + ": key 'participants[" + std::to_string(i) + "].name': must have 1 to 63 characters");
      if (!names.insert(n).second || (n == "time-master" && !has_master))
        throw ScenarioError(origin_ + ": key 'participants[" + std::to_string(i) + "].name': duplicate name '" + n + "'");
      add(n, ps[i]["role"].as<std::string>(), ps[i]["vehicle_id"].as<uint16_t>(), ps[i]["host"].as<std::string>());
    }
    place_on_hosts(root_, origin_, roster_);
    return;
  }
  add("time-master", "time_master", 0, "local");
  add("atmosphere", "atmosphere", 0, "local");
  add("tanker", "tanker", 0, "local");
  for (auto id : receiver_ids()) {
    const YAML::Node& root = root_;
    const YAML::Node r = root["receivers"][receiver_index(id)];  // const lookups: nothing is inserted
    // receivers[i].<place>.fmu set: an FMU participant (role fmu) in that service's place.
    auto place = [&](const std::string& service) {
      add(service + "-" + std::to_string(id), r[service]["fmu"] ? "fmu" : service, id, "local");
      if (r[service]["fmu"]) roster_.back().place = service;
    };
    add("receiver-" + std::to_string(id), "receiver", id, "local");
    place("sensor");
    place("guidance");
  }
  if (root_["run"]["recorder"].as<bool>()) add("recorder", "recorder", 0, "local");
  place_on_hosts(root_, origin_, roster_);
}

YAML::Node Scenario::node(const std::string& path) const {
  // Walk with reset() (yaml-cpp's operator= would overwrite the node it refers to) and
  // const lookups (a non-const operator[] would insert).
  YAML::Node walk;
  walk.reset(root_);
  for (const auto& seg : split_path(path)) {
    if (seg.front() == '[') {
      size_t i = std::stoul(seg.substr(1, seg.size() - 2));
      if (!walk.IsSequence() || i >= walk.size())
        throw ScenarioError(origin_ + ": key '" + path + "': no such list element");
      const YAML::Node& cw = walk;
      walk.reset(cw[i]);
    } else {
      const YAML::Node& cw = walk;
      if (!cw.IsMap() || !cw[seg])
        throw ScenarioError(origin_ + ": key '" + path + "': not in the scenario");
      walk.reset(cw[seg]);
    }
  }
  return walk;
}

bool Scenario::has(const std::string& path) const {
  try {
    node(path);
    return true;
  } catch (const ScenarioError&) {
    return false;
  }
}

std::array<double, 3> Scenario::vec3(const std::string& path) const {
  auto n = node(path);
  if (!n.IsSequence() || n.size() != 3)
    throw ScenarioError(origin_ + ": key '" + path + "': must be a list of three numbers");
  return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()};
}

void Scenario::cache() {
  name_ = root_["name"].as<std::string>();
  seed_ = root_["seed"].as<uint64_t>();
  uint32_t h = 2166136261u;  // FNV-1a of "name:seed"
  for (unsigned char c : name_ + ":" + std::to_string(seed_)) {
    h ^= c;
    h *= 16777619u;
  }
  run_id_ = h;
  dt_ = root_["run"]["dt_s"].as<double>();
  end_step_ = static_cast<uint32_t>(std::llround(root_["run"]["duration_s"].as<double>() / dt_));
  domain_ = root_["run"]["domain"].as<int>();
}

const RosterEntry& Scenario::participant(const std::string& name) const {
  for (const auto& e : roster_)
    if (e.name == name) return e;
  std::string names;
  for (const auto& e : roster_) names += (names.empty() ? "" : ", ") + e.name;
  throw ScenarioError(origin_ + ": participant '" + name + "' is not in the roster (roster: " + names + ")");
}

size_t Scenario::receiver_index(uint16_t id) const {
  for (size_t i = 0; i < root_["receivers"].size(); ++i)
    if (root_["receivers"][i]["id"].as<int>() == id) return i;
  throw ScenarioError(origin_ + ": no receiver with id " + std::to_string(id) + " in receivers");
}
size_t Scenario::drogue_index(uint16_t id) const {
  for (size_t i = 0; i < root_["tanker"]["drogues"].size(); ++i)
    if (root_["tanker"]["drogues"][i]["id"].as<int>() == id) return i;
  throw ScenarioError(origin_ + ": no drogue with id " + std::to_string(id) + " in tanker.drogues");
}
std::vector<uint16_t> Scenario::receiver_ids() const {
  std::vector<uint16_t> v;
  for (size_t i = 0; i < root_["receivers"].size(); ++i) v.push_back(root_["receivers"][i]["id"].as<uint16_t>());
  return v;
}
std::vector<uint16_t> Scenario::drogue_ids() const {
  std::vector<uint16_t> v;
  for (size_t i = 0; i < root_["tanker"]["drogues"].size(); ++i)
    v.push_back(root_["tanker"]["drogues"][i]["id"].as<uint16_t>());
  return v;
}

std::string Scenario::effective_yaml() const {
  YAML::Emitter e;
  e << root_;
  return std::string("# effective scenario (every default and seed written out)\n") + e.c_str() + "\n";
}

}  // namespace aar
