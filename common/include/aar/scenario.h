#pragma once
// Scenario files: YAML, validated against the schema of every section (schema.h).
// Unknown keys, wrong types, out-of-range values, duplicate names and missing required
// fields are refused with a ScenarioError naming the file and the key. Defaults and
// per-process seeds are filled in, so effective_yaml() is the complete, reproducible
// description of a run.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace aar {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RosterEntry {
  uint16_t index = 0;      // index in the roster (Join / StepDone key)
  std::string name;        // unique participant name, e.g. "receiver-1"
  std::string role;        // time_master, atmosphere, tanker, receiver, sensor, guidance, recorder, test
  uint16_t vehicle_id = 0; // receiver id or drogue id this participant serves (0: none)
  std::string host;        // host this participant runs on ("local" by default)
  std::string place;       // role fmu: the service whose place it takes ("sensor", "guidance"); else ""
};

class Scenario {
 public:
  /// Loads and validates a scenario file. Throws ScenarioError ("FILE: key 'a.b': ...").
  static Scenario load(const std::string& path);
  /// Same, from text; `origin` names the source in error messages.
  static Scenario parse(const std::string& yaml_text, const std::string& origin);

  const YAML::Node& root() const { return root_; }
  const std::string& origin() const { return origin_; }

  /// Value at a dotted path ("tanker.hose.length_m", "receivers[0].guidance.strategy").
  /// Every schema key has a value after loading (defaults filled).
  template <class T>
  T get(const std::string& path) const { return node(path).as<T>(); }
  std::array<double, 3> vec3(const std::string& path) const;
  YAML::Node node(const std::string& path) const;  // throws ScenarioError if absent
  bool has(const std::string& path) const;

  // Cached at load (they are read every step; a YAML lookup costs microseconds).
  const std::string& name() const { return name_; }
  uint64_t seed() const { return seed_; }          // master seed
  uint32_t run_id() const { return run_id_; }      // hash of name and master seed
  double dt() const { return dt_; }                // [s] step length
  uint32_t end_step() const { return end_step_; }  // number of steps: round(duration / dt)
  int domain() const { return domain_; }           // DDS domain id
  void set_domain(int d) {
    root_["run"]["domain"] = d;
    domain_ = d;
  }

  const std::vector<RosterEntry>& roster() const { return roster_; }
  const RosterEntry& participant(const std::string& name) const;  // throws if unknown

  /// Index of the receivers[] entry with this id; throws if none.
  size_t receiver_index(uint16_t receiver_id) const;
  /// Index of the tanker.drogues[] entry with this id; throws if none.
  size_t drogue_index(uint16_t drogue_id) const;
  std::vector<uint16_t> receiver_ids() const;
  std::vector<uint16_t> drogue_ids() const;

  /// The complete scenario with every default and seed written out.
  std::string effective_yaml() const;

 private:
  YAML::Node root_;
  std::string origin_;
  std::vector<RosterEntry> roster_;
  std::string name_;
  uint64_t seed_ = 0;
  uint32_t run_id_ = 0;
  double dt_ = 0.0;
  uint32_t end_step_ = 0;
  int domain_ = 0;
  void build_roster();
  void cache();
};

/// Seed for one random process, derived from the master seed and a stream name
/// (SplitMix64 over FNV-1a of the name); used when the scenario does not set one.
uint64_t derive_seed(uint64_t master, const std::string& stream);

}  // namespace aar
