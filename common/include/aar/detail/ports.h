#pragma once
// The ports a node declares (inputs and outputs with their keys), free of DDS. Part of
// the lockstep core (aar/lockstep.h); not part of the service API. A driver (the DDS
// runtime, the in-process composition, a unit test) feeds inputs with accept() and
// connects outputs to sinks; the core stamps and flushes the outputs after each step.
#include <spdlog/logger.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <typeindex>
#include <utility>
#include <vector>

#include "aar/scenario.h"
#include "aar/topics.h"

namespace aar {

template <class T>
class Input;
template <class T>
class Output;

namespace lockstep {

/// The one place a header is stamped: run id, step, sim_time = step * dt.
inline void stamp(msg::Stamp& h, uint32_t run_id, uint32_t step, double dt) {
  h.run_id(run_id);
  h.step(step);
  h.sim_time(step * dt);
}

/// What a participant accepts from its inputs: samples of this run stamped at most
/// newest_allowed (later ones are "from the future": the window's end).
struct StampPolicy {
  uint32_t run_id = 0;
  uint32_t newest_allowed = 0;
};

/// Identity of a writer as the driver knows it (DDS: the 16-byte GUID of the
/// publication, whose first 12 bytes are its participant's GUID prefix; in-process: the
/// member's index in the prefix). Compared, and printed in messages.
using WriterId = std::array<uint8_t, 16>;
/// The participant part of a writer's id (DDS: the GUID prefix).
using Prefix = std::array<uint8_t, 12>;
inline Prefix prefix_of(const WriterId& w) {
  Prefix p{};
  std::copy(w.begin(), w.begin() + 12, p.begin());
  return p;
}
std::string to_string(const WriterId& w);
std::string to_string(const Prefix& p);

/// Reasons an input sample is refused without stopping the run (idl/PROTOCOL.md
/// "Refused inputs"), counted per topic.
namespace refusal {
constexpr const char* foreign_run = "foreign run id";     // another run on this domain
constexpr const char* ahead = "ahead of the grant";       // stamped later than any correct writer can be
constexpr const char* unknown_key = "unknown key";         // a key no body or participant of the scenario has
}  // namespace refusal

/// Refused samples per topic and reason; the first message of each kept for the logs.
class RefusalCounts {
 public:
  /// Counts one; returns the new count (1: the first of its kind, worth a log line).
  uint64_t add(const std::string& topic, const char* reason, const std::string& message) {
    auto& e = counts_[{topic, reason}];
    if (e.n++ == 0) e.first = message;
    return e.n;
  }
  struct Entry {
    uint64_t n = 0;
    std::string first;
  };
  const std::map<std::pair<std::string, std::string>, Entry>& counts() const { return counts_; }
  uint64_t total() const {
    uint64_t t = 0;
    for (const auto& [k, e] : counts_) t += e.n;
    return t;
  }
  /// "aar/Tick foreign run id 3, aar/TestSignal ahead of the grant 1" (empty: none).
  std::string summary() const;
  /// JSON object {"<topic>": {"<reason>": n, ...}, ...}.
  std::string json() const;

 private:
  std::map<std::pair<std::string, std::string>, Entry> counts_;
};

/// Who is who in a run (idl/PROTOCOL.md "Owners"): every roster participant, the time
/// master included, is identified by the GUID prefix of the writer of its Join. Every
/// topic and key has one owner, the first roster participant whose sample of it was
/// accepted; a sample of this run from any other writer, or a second, different sample
/// of the owner for one key and stamp, is a conflict that stops the run.
class Owners {
 public:
  struct Who {
    uint16_t index = 0;
    std::string name, role, host;
    uint32_t pid = 0;
  };
  Owners() = default;
  /// `roster`: every participant expected to Join (the time master included).
  Owners(uint32_t run_id, const std::vector<RosterEntry>& roster);
  /// A Join from `writer`. One of this run whose index, name and role match the roster
  /// identifies the writer's participant (a participant re-created before INIT has a
  /// second prefix for the same entry). Returns false for a Join of another run or not
  /// of the roster (the caller counts it as refused).
  bool on_join(const msg::Join& j, const WriterId& writer);
  /// Every roster participant identified: inputs may be checked from now on.
  bool complete() const { return identified_ == expected_.size(); }
  /// Roster participants not identified yet ("'a' (test), 'b' (test)").
  std::string missing() const;
  /// The roster participant of `p`, or null.
  const Who* who(const Prefix& p) const {
    if (last_ && *last_prefix_ == p) return last_;
    auto it = who_.find(p);
    if (it == who_.end()) return nullptr;
    last_prefix_ = &it->first;
    last_ = &it->second;
    return last_;
  }
  /// "'tanker' (#2, GUID prefix ..., pid 12 on h)", or for a writer outside the roster
  /// "GUID prefix ... (not a roster participant[, what discovery says])".
  std::string describe(const Prefix& p) const;
  /// What the driver knows of a writer outside the roster (DDS: discovery data); may be empty.
  std::function<std::string(const Prefix&)> describe_unknown;

  /// The ownership rule for one sample of this run: "" if `writer` may write `topic`
  /// `key` (claiming it when the key has no owner yet), else the conflict. `owner` is
  /// the caller's record of the key's owner.
  std::string check(const char* topic, uint32_t key, uint32_t stamp, const WriterId& writer,
                    std::optional<Prefix>& owner) const;
  /// The message for two different samples of the owner for one key and stamp.
  std::string twice(const char* topic, uint32_t key, uint32_t stamp, const Prefix& owner) const;

 private:
  uint32_t run_id_ = 0;
  std::map<uint16_t, RosterEntry> expected_;
  std::map<Prefix, Who> who_;
  size_t identified_ = 0;
  std::vector<bool> seen_;  // by roster index
  mutable const Prefix* last_prefix_ = nullptr;
  mutable const Who* last_ = nullptr;
};

/// What became of one input sample.
struct Verdict {
  enum Kind {
    stored,    // kept for its step
    repeat,    // the same sample again from its owner: nothing to do
    refused,   // ignored and counted (`reason`, `message`)
    conflict,  // the run must stop (`message`)
  } kind = stored;
  const char* reason = nullptr;
  std::string message;
};

/// The keys a scenario gives `topic` (its bodies and test participants), for the
/// "unknown key" refusal; nullopt for a topic without a fixed key set.
std::optional<std::vector<uint32_t>> scenario_keys(const Scenario& sc, const std::string& topic);

}  // namespace lockstep

namespace detail {

class InputBase {
 public:
  virtual ~InputBase() = default;
  /// True if every expected key has a sample stamped k; else lists the missing keys.
  virtual bool complete(uint32_t k, std::vector<uint32_t>* missing = nullptr) const = 0;
  /// Drops samples stamped below k.
  virtual void prune(uint32_t k) = 0;
  virtual const char* topic() const = 0;
  virtual void set_known_keys(std::optional<std::vector<uint32_t>> keys) = 0;
  void expect(uint32_t key) {
    if (std::find(expected_.begin(), expected_.end(), key) == expected_.end()) expected_.push_back(key);
  }
  const std::vector<uint32_t>& expected() const { return expected_; }

 private:
  std::vector<uint32_t> expected_;
};

template <class T>
class TypedInput : public InputBase {
 public:
  /// Stores a received sample (the stamp policy, idl/PROTOCOL.md "Stamping rule" and
  /// "Owners"): a sample of another run, or stamped beyond `policy.newest_allowed`, or
  /// with a key the scenario does not have, is refused; with `owners`, a sample from a
  /// writer that is not the key's owner, or a second, different one of the owner for one
  /// key and stamp, is a conflict; the same sample again is a repeat.
  lockstep::Verdict accept(const T& s, const lockstep::StampPolicy& policy, const lockstep::WriterId& writer = {},
                           const lockstep::Owners* owners = nullptr) {
    using lockstep::Verdict;
    const auto& h = s.header();
    const uint32_t key = TopicTraits<T>::key(s);
    const char* topic = TopicTraits<T>::name;
    if (h.run_id() != policy.run_id)
      return {Verdict::refused, lockstep::refusal::foreign_run,
              std::string(topic) + ": sample for run " + std::to_string(h.run_id()) + " (this run is " +
                  std::to_string(policy.run_id) + "), key " + std::to_string(key) + ", writer " +
                  lockstep::to_string(lockstep::prefix_of(writer)) + ": ignored"};
    std::optional<lockstep::Prefix>* owner = nullptr;
    if (owners) {
      owner = &owners_[key];
      std::string c = owners->check(topic, key, h.step(), writer, *owner);
      if (!c.empty()) return {Verdict::conflict, nullptr, std::move(c)};
    }
    if (h.step() > policy.newest_allowed)
      return {Verdict::refused, lockstep::refusal::ahead,
              std::string(topic) + ": sample stamped " + std::to_string(h.step()) +
                  " is ahead of the grant (newest allowed " + std::to_string(policy.newest_allowed) + "), key " +
                  std::to_string(key) + ": ignored"};
    if (known_ && !std::binary_search(known_->begin(), known_->end(), key))
      return {Verdict::refused, lockstep::refusal::unknown_key,
              std::string(topic) + ": key " + std::to_string(key) + " (stamp " + std::to_string(h.step()) +
                  ") belongs to no body or participant of the scenario: ignored"};
    auto& slot = store_[h.step()];
    auto it = slot.find(key);
    if (it != slot.end()) {
      if (it->second == s) return {Verdict::repeat, nullptr, {}};
      return {Verdict::conflict, nullptr,
              owners && owner && *owner ? owners->twice(topic, key, h.step(), **owner)
                                        : std::string("conflicting samples on ") + topic + " key " +
                                              std::to_string(key) + " stamp " + std::to_string(h.step()) +
                                              ": two different samples"};
    }
    slot.emplace(key, s);
    return {};
  }
  /// The keys the scenario has for this topic (the "unknown key" refusal); none: any key.
  void set_known_keys(std::optional<std::vector<uint32_t>> keys) override {
    known_ = std::move(keys);
    if (known_) std::sort(known_->begin(), known_->end());
  }
  bool complete(uint32_t k, std::vector<uint32_t>* missing) const override {
    auto it = store_.find(k);
    bool ok = true;
    for (uint32_t key : expected()) {
      if (it == store_.end() || !it->second.count(key)) {
        ok = false;
        if (missing) missing->push_back(key);
      }
    }
    return ok;
  }
  void prune(uint32_t k) override { store_.erase(store_.begin(), store_.lower_bound(k)); }
  const char* topic() const override { return TopicTraits<T>::name; }
  const T* find(uint32_t key, uint32_t k) const {
    auto it = store_.find(k);
    if (it == store_.end()) return nullptr;
    auto jt = it->second.find(key);
    return jt == it->second.end() ? nullptr : &jt->second;
  }
  std::vector<const T*> all_at(uint32_t k) const {
    std::vector<const T*> v;
    auto it = store_.find(k);
    if (it == store_.end()) return v;
    for (auto& kv : it->second) v.push_back(&kv.second);
    return v;
  }

 private:
  std::map<uint32_t, std::map<uint32_t, T>> store_;  // step -> key -> sample
  std::map<uint32_t, std::optional<lockstep::Prefix>> owners_;  // key -> its owner, once known
  std::optional<std::vector<uint32_t>> known_;
};

class OutputBase {
 public:
  virtual ~OutputBase() = default;
  virtual const char* topic() const = 0;
  /// Stamps every sample written since the last flush and hands it to the sinks.
  virtual void flush(uint32_t run_id, uint32_t step, double dt) = 0;
  /// Drops what was written since the last flush (the step failed).
  virtual void discard() = 0;
  void produces(uint32_t key) {
    if (std::find(produced_.begin(), produced_.end(), key) == produced_.end()) produced_.push_back(key);
  }
  const std::vector<uint32_t>& produced() const { return produced_; }
  /// Any key (a replay of a recording: the file decides).
  void produces_any() { any_key_ = true; }
  bool any_key() const { return any_key_; }
  bool declared(uint32_t key) const {
    return any_key_ || std::find(produced_.begin(), produced_.end(), key) != produced_.end();
  }
  /// Writes are allowed only inside the core's step call (initialize, step).
  void open(bool yes) { open_ = yes; }
  bool is_open() const { return open_; }

 private:
  std::vector<uint32_t> produced_;
  bool any_key_ = false;
  bool open_ = false;
};

template <class T>
class TypedOutput : public OutputBase {
 public:
  using Sink = std::function<void(T&)>;
  const char* topic() const override { return TopicTraits<T>::name; }
  /// Queues a sample of the step in progress (stamped when the step returns).
  void write(const T& s) {
    if (!is_open()) throw std::logic_error("outputs can only be written in initialize() and step()");
    const uint32_t key = TopicTraits<T>::key(s);
    if (!declared(key))
      throw std::logic_error(std::string("wrote ") + TopicTraits<T>::name + " with key " + std::to_string(key) +
                             ", which this participant did not declare (ctx.output<T>().produces(key) in "
                             "declare())");
    pending_.push_back(s);
  }
  void add_sink(Sink sink) { sinks_.push_back(std::move(sink)); }
  void flush(uint32_t run_id, uint32_t step, double dt) override {
    for (auto& s : pending_) {
      lockstep::stamp(s.header(), run_id, step, dt);
      for (auto& sink : sinks_) sink(s);
    }
    pending_.clear();
  }
  void discard() override { pending_.clear(); }

 private:
  std::vector<T> pending_;
  std::vector<Sink> sinks_;
};

/// A node's ports and what its context shows it (scenario, self, log, run folder).
/// Owned by the driver; the node sees it through NodeContext.
class Ports {
 public:
  Ports(const Scenario& scenario, const RosterEntry& self, std::filesystem::path run_dir,
        std::shared_ptr<spdlog::logger> log)
      : scenario_(scenario), self_(self), run_dir_(std::move(run_dir)), log_(std::move(log)) {}
  Ports(const Ports&) = delete;
  Ports& operator=(const Ports&) = delete;

  template <class T>
  Input<T>& input();
  template <class T>
  Output<T>& output();

  /// The typed input / output of T, or null if not declared.
  template <class T>
  TypedInput<T>* find_input() const {
    auto it = inputs_by_type_.find(std::type_index(typeid(T)));
    return it == inputs_by_type_.end() ? nullptr : static_cast<TypedInput<T>*>(it->second.impl);
  }
  template <class T>
  TypedOutput<T>* find_output() const {
    auto it = outputs_by_type_.find(std::type_index(typeid(T)));
    return it == outputs_by_type_.end() ? nullptr : static_cast<TypedOutput<T>*>(it->second.impl);
  }
  InputBase* find_input(const std::type_index& type) const {
    auto it = inputs_by_type_.find(type);
    return it == inputs_by_type_.end() ? nullptr : it->second.impl;
  }

  /// In declaration order.
  const std::vector<InputBase*>& inputs() const { return inputs_; }
  const std::vector<OutputBase*>& outputs() const { return outputs_; }
  /// Types of the declared outputs, in declaration order.
  const std::vector<std::type_index>& output_types() const { return output_types_; }

  /// After configure(): no more ports. Throws ScenarioError for an output with no key.
  void close();
  bool closed() const { return closed_; }

  /// Called for every newly declared input / output (the DDS driver makes its reader
  /// or writer here). Set before configure().
  std::function<void(const std::type_index&, InputBase*)> on_new_input;
  std::function<void(const std::type_index&, OutputBase*)> on_new_output;

  const Scenario& scenario() const { return scenario_; }
  const RosterEntry& self() const { return self_; }
  spdlog::logger& log() const { return *log_; }
  const std::shared_ptr<spdlog::logger>& log_ptr() const { return log_; }
  const std::filesystem::path& run_dir() const { return run_dir_; }

 private:
  struct Entry {
    InputBase* impl = nullptr;
    std::shared_ptr<void> port;  // the Input<T> handed to the node
  };
  struct OutEntry {
    OutputBase* impl = nullptr;
    std::shared_ptr<void> port;
  };
  const Scenario& scenario_;
  RosterEntry self_;
  std::filesystem::path run_dir_;
  std::shared_ptr<spdlog::logger> log_;
  bool closed_ = false;
  std::vector<std::unique_ptr<InputBase>> owned_inputs_;
  std::vector<std::unique_ptr<OutputBase>> owned_outputs_;
  std::vector<InputBase*> inputs_;
  std::vector<OutputBase*> outputs_;
  std::vector<std::type_index> output_types_;
  std::map<std::type_index, Entry> inputs_by_type_;
  std::map<std::type_index, OutEntry> outputs_by_type_;
};

}  // namespace detail
}  // namespace aar
