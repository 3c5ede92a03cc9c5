#pragma once
// Implementation details of node.h (templates). Not part of the service API.
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

#include <fastdds/dds/subscriber/ReadCondition.hpp>

#include "aar/dds.h"

namespace aar::detail {

/// Validates an incoming sample's header; returns an empty string if it is acceptable,
/// else the reason to refuse it.
struct StampPolicy {
  uint32_t run_id = 0;
  uint32_t newest_allowed = 0;  // samples stamped later than this are "from the future"
};

class InputBase {
 public:
  virtual ~InputBase() = default;
  /// Moves every available sample into the store. Refused samples are counted and
  /// described in `refusals` (one line each).
  virtual void drain(const StampPolicy& policy, std::vector<std::string>& refusals) = 0;
  /// True if every expected key has a sample stamped k.
  virtual bool complete(uint32_t k, std::vector<uint32_t>* missing = nullptr) const = 0;
  /// Drops samples stamped below k.
  virtual void prune(uint32_t k) = 0;
  virtual const char* topic() const = 0;
  std::vector<uint32_t> expected;
  dds::DataReader* reader = nullptr;
};

template <class T>
class TypedInput : public InputBase {
 public:
  void drain(const StampPolicy& policy, std::vector<std::string>& refusals) override {
    take_all<T>(reader, [&](const T& s, const dds::SampleInfo& info) {
      const auto& h = s.header();
      const uint32_t key = TopicTraits<T>::key(s);
      if (h.run_id() != policy.run_id) {
        refusals.push_back(std::string(TopicTraits<T>::name) + ": sample for run " + std::to_string(h.run_id()) +
                           " (this run is " + std::to_string(policy.run_id) + "), key " + std::to_string(key) +
                           ", writer " + handle_to_string(info.publication_handle) + ": ignored");
        return;
      }
      if (h.step() > policy.newest_allowed) {
        refusals.push_back(std::string(TopicTraits<T>::name) + ": sample stamped " + std::to_string(h.step()) +
                           " is ahead of the grant (newest allowed " + std::to_string(policy.newest_allowed) +
                           "), key " + std::to_string(key) + ": ignored");
        return;
      }
      auto& slot = store[h.step()];
      if (slot.count(key)) {
        if (!(slot[key] == s)) {
          refusals.push_back(std::string(TopicTraits<T>::name) + ": a second, different sample stamped " +
                             std::to_string(h.step()) + " for key " + std::to_string(key) +
                             " (two writers for one key?): kept the first");
        }
        return;
      }
      slot.emplace(key, s);
    });
  }
  bool complete(uint32_t k, std::vector<uint32_t>* missing) const override {
    auto it = store.find(k);
    bool ok = true;
    for (uint32_t key : expected) {
      if (it == store.end() || !it->second.count(key)) {
        ok = false;
        if (missing) missing->push_back(key);
      }
    }
    return ok;
  }
  void prune(uint32_t k) override { store.erase(store.begin(), store.lower_bound(k)); }
  const char* topic() const override { return TopicTraits<T>::name; }
  /// In-process delivery (no DDS): the same store, the same first-sample-wins rule.
  void push(const T& s) { store[s.header().step()].emplace(TopicTraits<T>::key(s), s); }
  std::map<uint32_t, std::map<uint32_t, T>> store;  // step -> key -> sample
};

class Runtime;
class OutputBase {
 public:
  virtual ~OutputBase() = default;
  /// In-process composition: deliver this output's samples to `in` too (if same type).
  virtual bool connect(InputBase* in) = 0;
  dds::DataWriter* writer = nullptr;  // null in an in-process composition
  Runtime* runtime = nullptr;
};

template <class T>
class TypedOutput : public OutputBase {
 public:
  bool connect(InputBase* in) override {
    auto* typed = dynamic_cast<TypedInput<T>*>(in);
    if (!typed) return false;
    local.push_back(typed);
    return true;
  }
  void deliver(const T& s) {
    for (auto* in : local) in->push(s);
  }
  std::vector<TypedInput<T>*> local;
};

/// State shared between the runtime and the ports it hands out.
class Runtime {
 public:
  /// `dds` null: an in-process composition (ports are connected by the composer).
  Runtime(const Scenario& scenario, const RosterEntry& self, const std::filesystem::path& run_dir,
          std::shared_ptr<spdlog::logger> log, Participant* dds);
  ~Runtime();

  int run(Node& node, bool debug);

  template <class T>
  Input<T>& make_input() {
    auto key = std::type_index(typeid(T));
    auto it = inputs_by_type_.find(key);
    if (it != inputs_by_type_.end()) return *static_cast<Input<T>*>(it->second.second.get());
    if (configured_) throw std::logic_error("inputs can only be declared in configure()");
    auto impl = std::make_unique<TypedInput<T>>();
    if (dds_) impl->reader = dds_->reader<T>();
    auto* raw = impl.get();
    inputs_.push_back(std::move(impl));
    auto port = std::shared_ptr<void>(new Input<T>(raw), [](void* p) { delete static_cast<Input<T>*>(p); });
    inputs_by_type_[key] = {raw, port};
    if (dds_) attach_reader(raw->reader);
    return *static_cast<Input<T>*>(port.get());
  }

  template <class T>
  Output<T>& make_output() {
    auto key = std::type_index(typeid(T));
    auto it = outputs_by_type_.find(key);
    if (it != outputs_by_type_.end()) return *static_cast<Output<T>*>(it->second.second.get());
    if (configured_) throw std::logic_error("outputs can only be declared in configure()");
    auto impl = std::make_unique<TypedOutput<T>>();
    if (dds_) impl->writer = dds_->writer<T>();
    impl->runtime = this;
    auto* raw = impl.get();
    outputs_.push_back(std::move(impl));
    auto port = std::shared_ptr<void>(new Output<T>(raw), [](void* p) { delete static_cast<Output<T>*>(p); });
    outputs_by_type_[key] = {raw, port};
    return *static_cast<Output<T>*>(port.get());
  }

  template <class T>
  void stamp_and_write(OutputBase* out, T& sample) {
    if (!writing_allowed_) throw std::logic_error("outputs can only be written in initialize() and step()");
    sample.header().run_id(scenario_.run_id());
    sample.header().step(out_step_);
    sample.header().sim_time(out_step_ * scenario_.dt());
    if (out->writer) {
      const auto t0 = std::chrono::steady_clock::now();
      write_sample(out->writer, sample);
      write_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++writes_;
    }
    static_cast<TypedOutput<T>*>(out)->deliver(sample);
  }

  // Where this participant's wall time goes (the per-step profile logged at the end).
  double write_s_ = 0.0;  // [s] in DataWriter::write (inside step())
  uint64_t writes_ = 0;   // samples written

  const Scenario& scenario_;
  RosterEntry self_;
  std::filesystem::path run_dir_;
  std::shared_ptr<spdlog::logger> log_;
  Participant* dds_;
  bool configured_ = false;

 private:
  void attach_reader(dds::DataReader* r, bool control = false);
  std::vector<std::unique_ptr<InputBase>> inputs_;
  std::vector<std::unique_ptr<OutputBase>> outputs_;
  std::map<std::type_index, std::pair<InputBase*, std::shared_ptr<void>>> inputs_by_type_;
  std::map<std::type_index, std::pair<OutputBase*, std::shared_ptr<void>>> outputs_by_type_;
  dds::WaitSet waitset_;       // control and input readers
  dds::WaitSet tick_waitset_;  // the Tick reader only
  dds::DataReader* control_reader_ = nullptr;
  std::vector<std::pair<dds::DataReader*, dds::ReadCondition*>> read_conditions_;
  uint32_t out_step_ = 0;
  bool writing_allowed_ = false;
  friend class RuntimeLoop;
  friend class InProcessComposition;
};

}  // namespace aar::detail

namespace aar {

template <class T>
void Input<T>::expect(uint32_t key) {
  for (auto k : impl_->expected)
    if (k == key) return;
  impl_->expected.push_back(key);
}
template <class T>
const std::vector<uint32_t>& Input<T>::expected() const {
  return impl_->expected;
}
template <class T>
const T* Input<T>::find(uint32_t key, uint32_t k) const {
  auto* typed = static_cast<detail::TypedInput<T>*>(impl_);
  auto it = typed->store.find(k);
  if (it == typed->store.end()) return nullptr;
  auto jt = it->second.find(key);
  return jt == it->second.end() ? nullptr : &jt->second;
}
template <class T>
const T& Input<T>::at(uint32_t key, uint32_t k) const {
  const T* s = find(key, k);
  if (!s) {
    throw InputError(std::string("no sample on ") + TopicTraits<T>::name + " with key " + std::to_string(key) +
                     " stamped " + std::to_string(k) + " (was it declared with expect()?)");
  }
  return *s;
}
template <class T>
std::vector<const T*> Input<T>::all_at(uint32_t k) const {
  std::vector<const T*> v;
  auto* typed = static_cast<detail::TypedInput<T>*>(impl_);
  auto it = typed->store.find(k);
  if (it == typed->store.end()) return v;
  for (auto& kv : it->second) v.push_back(&kv.second);
  return v;
}

template <class T>
void Output<T>::write(T& sample) {
  impl_->runtime->stamp_and_write(impl_, sample);
}

template <class T>
Input<T>& NodeContext::input() {
  return rt_->make_input<T>();
}
template <class T>
Output<T>& NodeContext::output() {
  return rt_->make_output<T>();
}

}  // namespace aar
