#include "node.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include "aar/receiver_lost.h"
#include "archive.h"
#include "binding.h"

namespace aar::fmu {

namespace {

char g_current_call[256] = "loading the FMU";

void set_call(const char* fmt, const std::string& name, double t) {
  std::snprintf(g_current_call, sizeof g_current_call, fmt, name.c_str(), t);
}

struct Ref {
  std::string topic, field;
  bool has_key = false;
  uint32_t key = 0;
};

// "Topic[key].field" or "Topic.field"; false if it is neither.
bool parse_ref(const std::string& s, Ref& r) {
  const size_t p = s.find_first_of(".[");
  if (p == std::string::npos || p == 0) return false;
  r.topic = s.substr(0, p);
  size_t q = p;
  if (s[p] == '[') {
    const size_t e = s.find(']', p);
    if (e == std::string::npos || e == p + 1) return false;
    const std::string k = s.substr(p + 1, e - p - 1);
    if (k.find_first_not_of("0123456789") != std::string::npos || k.size() > 9) return false;
    r.has_key = true;
    r.key = static_cast<uint32_t>(std::stoul(k));
    q = e + 1;
  }
  if (q >= s.size() || s[q] != '.' || q + 1 >= s.size()) return false;
  r.field = s.substr(q + 1);
  return true;
}

std::string topic_names(bool writable_only) {
  std::string out;
  for (const auto& t : topics())
    if (!writable_only || t.writable) out += (out.empty() ? "" : ", ") + t.name;
  return out;
}

std::string field_names(const Topic& t) {
  std::string out;
  for (const auto& f : t.fields) out += (out.empty() ? "" : ", ") + f.name;
  return out;
}

}  // namespace

const char* FmuNode::current_call() { return g_current_call; }

FmuNode::~FmuNode() {
  if (truth_) std::fclose(truth_);
}

size_t FmuNode::port_index(std::vector<Port>& ports, const Topic* t, uint32_t key) {
  for (size_t i = 0; i < ports.size(); ++i)
    if (ports[i].topic == t && ports[i].key == key) return i;
  ports.push_back({t, key});
  return ports.size() - 1;
}

void FmuNode::plan(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  const RosterEntry& self = ctx.self();
  const std::string& origin = sc.origin();
  place_ = self.place;
  if (place_.empty())
    throw ScenarioError(origin + ": participant '" + self.name +
                        "' has role fmu but takes no service's place: an FMU participant is made by "
                        "receivers[i].sensor.fmu or receivers[i].guidance.fmu");
  receiver_id_ = self.vehicle_id;
  const size_t ri = sc.receiver_index(receiver_id_);
  const std::string r = "receivers[" + std::to_string(ri) + "]";
  section_ = r + "." + place_;
  drogue_id_ = static_cast<uint16_t>(sc.get<int>(r + ".drogue"));
  fmu_path_ = sc.get<std::string>(section_ + ".fmu");
  fmu_name_ = std::filesystem::path(fmu_path_).filename().string();
  const std::string fmu_key = section_ + ".fmu";
  try {
    Archive ar(fmu_path_);
    if (!ar.has("modelDescription.xml"))
      throw FmuError("FMU '" + fmu_name_ + "' has no modelDescription.xml at the top of its archive");
    md_ = parse_model_description(ar.read("modelDescription.xml"), "FMU '" + fmu_name_ + "'");
    check_fmu(md_, fmu_name_, fmu_key, ar.entries());
  } catch (const FmuError& e) {
    const std::string w = e.what();
    throw ScenarioError(origin + ": " + (w.rfind("key '", 0) == 0 ? w : "key '" + fmu_key + "': " + w));
  }

  auto fail = [&](const std::string& key, const std::string& what) {
    throw ScenarioError(origin + ": key '" + key + "': FMU '" + fmu_name_ + "': " + what);
  };
  auto resolve = [&](const std::string& key, const std::string& text, bool output, const Topic*& t,
                     uint32_t& k, const Field*& f) {
    Ref ref;
    if (!parse_ref(text, ref))
      fail(key, "'" + text + "' is not a topic field; write Topic[key].field or Topic.field, e.g. "
                "ReceiverState[1].probe_d.x");
    t = topic(ref.topic);
    if (!t) fail(key, "no topic '" + ref.topic + "' (an FMU can read " + topic_names(false) + ")");
    if (output && !t->writable)
      fail(key, "an FMU cannot publish " + ref.topic + " (it can publish " + topic_names(true) + ")");
    f = t->field(ref.field);
    if (!f) fail(key, ref.topic + " has no field '" + ref.field + "' (its fields: " + field_names(*t) + ")");
    k = ref.has_key ? ref.key : (t->name == "DrogueState" ? drogue_id_ : t->name == "TankerState" ? 1u : receiver_id_);
    if (output && k != receiver_id_)
      fail(key, "publishes " + ref.topic + " with key " + std::to_string(k) + ", but this participant is in receiver " +
                    std::to_string(receiver_id_) + "'s place (key " + std::to_string(receiver_id_) + ")");
  };
  auto check = [&](const Binding& b) -> const Variable& {
    try {
      return check_binding(md_, fmu_name_, b);
    } catch (const FmuError& e) {
      throw ScenarioError(origin + ": " + e.what());
    }
  };

  const YAML::Node sec = sc.node(section_);
  for (const char* which : {"inputs", "outputs"}) {
    const bool output = std::strcmp(which, "outputs") == 0;
    std::set<std::string> targets;
    if (!sec[which]) continue;
    for (auto it = sec[which].begin(); it != sec[which].end(); ++it) {
      const std::string var = it->first.as<std::string>();
      const std::string text = it->second.as<std::string>();
      const std::string key = section_ + "." + which + "." + var;
      const Topic* t = nullptr;
      const Field* f = nullptr;
      uint32_t k = 0;
      resolve(key, text, output, t, k, f);
      const std::string what = t->name + "[" + std::to_string(k) + "]." + f->name;
      if (output && !targets.insert(what).second) fail(key, what + " is already the image of another output");
      Binding b;
      b.key = key;
      b.variable = var;
      b.direction = output ? Direction::Output : Direction::Input;
      b.type = f->type;
      b.unit = f->unit;
      b.what = what;
      const Variable& v = check(b);
      Link l;
      l.port = port_index(output ? out_ports_ : in_ports_, t, k);
      l.field = f;
      l.vr = v.value_reference;
      l.type = v.type == VarType::Enumeration ? VarType::Integer : v.type;
      l.variable = var;
      (output ? outputs_ : inputs_).push_back(l);
    }
  }
  if (outputs_.empty())
    fail(section_ + ".outputs", "no outputs are mapped: the participant would publish nothing (map the " + place_ +
                                    "'s topic fields, e.g. relative_x: RelativeMeasurement.relative_d.x)");
  if (sec["parameters"])
    for (auto it = sec["parameters"].begin(); it != sec["parameters"].end(); ++it) {
      Binding b;
      b.key = section_ + ".parameters." + it->first.as<std::string>();
      b.variable = it->first.as<std::string>();
      b.direction = Direction::Parameter;
      b.value = it->second.as<std::string>();
      const Variable& v = check(b);
      Parameter p;
      p.var = v;
      p.text = b.value;
      if (v.type != VarType::String) p.number = parse_number(b, v, fmu_name_);
      parameters_.push_back(p);
    }
}

void FmuNode::declare(NodeContext& ctx) {
  plan(ctx);
  for (const auto& p : in_ports_) {
    auto& r = readers_[p.topic->name];
    if (!r) r = p.topic->input(ctx);
    r->expect(p.key);
  }
  for (const auto& p : out_ports_) {
    auto& w = writers_[p.topic->name];
    if (!w) w = p.topic->output(ctx);
    w->produces(p.key);
  }
  if (place_ == "sensor") {
    // The sensor's truth file records the true scene it was given.
    for (const char* n : {"DrogueState", "ReceiverState"}) {
      auto& r = readers_[n];
      if (!r) r = topic(n)->input(ctx);
    }
    truth_drogue_ = readers_["DrogueState"].get();
    truth_receiver_ = readers_["ReceiverState"].get();
    truth_drogue_->expect(drogue_id_);
    truth_receiver_->expect(receiver_id_);
  }
}

void FmuNode::configure(NodeContext& ctx) {
  log_ = &ctx.log();
  for (const auto& l : inputs_)
    (l.type == VarType::Real ? in_real_ : l.type == VarType::Integer ? in_int_ : in_bool_).push_back(l.vr);
  for (const auto& l : outputs_)
    (l.type == VarType::Real ? out_real_ : l.type == VarType::Integer ? out_int_ : out_bool_).push_back(l.vr);
  spdlog::logger* log = log_;
  const std::string name = fmu_name_;
  LogSink sink = [log, name](fmi2Status st, const std::string& cat, const std::string& m) {
    const std::string c = cat.empty() ? "" : " [" + cat + "]";
    if (st == fmi2OK) log->info("FMU {}{}: {}", name, c, m);
    else if (st == fmi2Warning) log->warn("FMU {}{}: {}", name, c, m);
    else log->error("FMU {}{} ({}): {}", name, c, status_name(st), m);
  };
  set_call("fmi2Instantiate of %s (t = %.6f s)", fmu_name_, 0.0);
  try {
    Archive ar(fmu_path_);
    fmu_ = std::make_unique<Instance>(ar, md_, fmu_name_, ctx.self().name, sink, true, ctx.run_dir());
    log_->info("FMU {} ({}, GUID {}) in {}'s place for receiver {}: extracted to {}, resources {}", fmu_name_,
               md_.model_identifier, md_.guid, place_, receiver_id_, fmu_->folder().string(), fmu_->resource_uri());
    std::vector<fmi2ValueReference> rv, iv, bv, sv;
    std::vector<fmi2Real> r;
    std::vector<fmi2Integer> i;
    std::vector<fmi2Boolean> b;
    std::vector<std::string> s;
    for (const auto& p : parameters_) {
      switch (p.var.type) {
        case VarType::Real: rv.push_back(p.var.value_reference), r.push_back(p.number); break;
        case VarType::Integer:
        case VarType::Enumeration: iv.push_back(p.var.value_reference), i.push_back(static_cast<fmi2Integer>(p.number)); break;
        case VarType::Boolean: bv.push_back(p.var.value_reference), b.push_back(p.number != 0.0); break;
        case VarType::String: sv.push_back(p.var.value_reference), s.push_back(p.text); break;
      }
      log_->info("FMU {}: parameter {} = {}", fmu_name_, p.var.name, p.text);
    }
    fmu_->set_real(rv, r);
    fmu_->set_integer(iv, i);
    fmu_->set_boolean(bv, b);
    fmu_->set_string(sv, s);
    set_call("initialization of %s (t = %.6f s)", fmu_name_, 0.0);
    fmu_->setup_experiment(0.0, static_cast<double>(ctx.end_step()) * ctx.dt());
    fmu_->enter_initialization();
    fmu_->exit_initialization();
  } catch (const FmuError& e) {
    throw std::runtime_error(e.what());
  }
}

void FmuNode::publish(uint32_t /*stamp_k*/, double t) {
  std::vector<fmi2Real> r;
  std::vector<fmi2Integer> i;
  std::vector<fmi2Boolean> b;
  fmu_->get_real(out_real_, r);
  fmu_->get_integer(out_int_, i);
  fmu_->get_boolean(out_bool_, b);
  std::vector<std::shared_ptr<void>> samples;
  for (const auto& p : out_ports_) samples.push_back(writers_[p.topic->name]->make(p.key));
  size_t ir = 0, ii = 0, ib = 0;
  for (const auto& l : outputs_) {
    double v = 0.0;
    if (l.type == VarType::Real) {
      v = r[ir++];
      if (!std::isfinite(v)) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.6f", t);
        throw std::runtime_error("FMU '" + fmu_name_ + "': output '" + l.variable + "' is not finite (" +
                                 std::to_string(v) + ") at t = " + buf + " s");
      }
    } else if (l.type == VarType::Integer) {
      v = i[ii++];
      if (v < l.field->lo || v > l.field->hi) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.6f", t);
        throw std::runtime_error("FMU '" + fmu_name_ + "': output '" + l.variable + "' = " + std::to_string(i[ii - 1]) +
                                 " at t = " + buf + " s is outside what " + l.field->name + " can hold [" +
                                 std::to_string(static_cast<long long>(l.field->lo)) + ", " +
                                 std::to_string(static_cast<long long>(l.field->hi)) + "]");
      }
    } else {
      v = b[ib++] ? 1.0 : 0.0;
    }
    l.field->set(samples[l.port].get(), v);
  }
  for (size_t k = 0; k < out_ports_.size(); ++k) writers_[out_ports_[k].topic->name]->write(samples[k].get());
}

void FmuNode::initialize(NodeContext& ctx) {
  if (place_ == "sensor") {
    const auto path = ctx.run_dir() / ("truth-" + std::to_string(receiver_id_) + ".csv");
    truth_ = std::fopen(path.c_str(), "w");
    if (!truth_) throw std::runtime_error("fmu: cannot write " + path.string());
    std::fprintf(truth_, "t,probe_x,probe_y,probe_z,drogue_x,drogue_y,drogue_z\n");
  }
  try {
    publish(0, 0.0);
  } catch (const FmuError& e) {
    throw std::runtime_error(e.what());
  }
}

void FmuNode::step(NodeContext& ctx, const StepInfo& s) {
  if (truth_) {
    // As aar-sensor writes it (services/sensor/node.cpp).
    const auto& d = *static_cast<const msg::DrogueState*>(truth_drogue_->at(drogue_id_, s.k));
    const auto& rs = *static_cast<const msg::ReceiverState*>(truth_receiver_->at(receiver_id_, s.k));
    const auto& dp = d.position_d();
    const auto& pp = rs.probe_d();
    if (!std::isfinite(dp.x()) || !std::isfinite(dp.y()) || !std::isfinite(dp.z()))
      throw InputError("fmu: DrogueState " + std::to_string(drogue_id_) + " stamped " + std::to_string(s.k) +
                       " has a non-finite position_d");
    if (!receiver_state_finite(rs)) {
      if (!lost_)
        ctx.log().warn("FMU {} for receiver {}: ReceiverState stamped {} (t = {:.3f} s) is not finite: the receiver "
                       "is lost; the FMU gets its non-finite inputs",
                       fmu_name_, receiver_id_, s.k, s.t);
      lost_ = true;
      std::fprintf(truth_, "%.6f,nan,nan,nan,%.9g,%.9g,%.9g\n", s.t, dp.x(), dp.y(), dp.z());
    } else {
      std::fprintf(truth_, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t, pp.x(), pp.y(), pp.z(), dp.x(), dp.y(),
                   dp.z());
    }
  }
  std::vector<const void*> samples;
  for (const auto& p : in_ports_) samples.push_back(readers_[p.topic->name]->at(p.key, s.k));
  std::vector<fmi2Real> r;
  std::vector<fmi2Integer> i;
  std::vector<fmi2Boolean> b;
  for (const auto& l : inputs_) {
    const double v = l.field->get(samples[l.port]);
    if (l.type == VarType::Real) r.push_back(v);
    else if (l.type == VarType::Integer) i.push_back(static_cast<fmi2Integer>(v));
    else b.push_back(v != 0.0 ? fmi2True : fmi2False);
  }
  try {
    set_call("fmi2SetReal/Integer/Boolean of %s (t = %.6f s)", fmu_name_, s.t);
    fmu_->set_real(in_real_, r);
    fmu_->set_integer(in_int_, i);
    fmu_->set_boolean(in_bool_, b);
    set_call("fmi2DoStep of %s from t = %.6f s", fmu_name_, s.t);
    fmu_->do_step(s.t, s.dt);
    set_call("fmi2Get* of %s (t = %.6f s)", fmu_name_, s.t + s.dt);
    publish(s.k + 1, s.t + s.dt);
  } catch (const FmuError& e) {
    throw std::runtime_error(e.what());
  }
}

void FmuNode::finish(NodeContext& ctx, bool completed) {
  if (truth_) {
    std::fclose(truth_);
    truth_ = nullptr;
  }
  if (!fmu_) return;
  if (completed) {
    try {
      fmu_->terminate();
    } catch (const FmuError& e) {
      fmu_.reset();
      throw std::runtime_error(e.what());
    }
  }
  ctx.log().info("FMU {}: {}; instance freed", fmu_name_, completed ? "terminated" : "run aborted");
  fmu_.reset();
}

}  // namespace aar::fmu
