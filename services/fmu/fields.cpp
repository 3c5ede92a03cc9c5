#include "fields.h"

namespace aar::fmu {

namespace {

template <class T>
class TypedIn : public InPort {
 public:
  explicit TypedIn(Input<T>& in) : in_(in) {}
  void expect(uint32_t key) override { in_.expect(key); }
  const void* at(uint32_t key, uint32_t k) const override { return &in_.at(key, k); }

 private:
  Input<T>& in_;
};

template <class T>
class TypedOut : public OutPort {
 public:
  TypedOut(Output<T>& out, std::function<void(T&, uint32_t)> set_key) : out_(out), set_key_(std::move(set_key)) {}
  void produces(uint32_t key) override { out_.produces(key); }
  std::shared_ptr<void> make(uint32_t key) const override {
    auto s = std::make_shared<T>();
    set_key_(*s, key);
    return s;
  }
  void write(const void* sample) override { out_.write(*static_cast<const T*>(sample)); }

 private:
  Output<T>& out_;
  std::function<void(T&, uint32_t)> set_key_;
};

template <class T>
struct Builder {
  Topic t;
  explicit Builder(const std::string& name) {
    t.name = name;
    t.input = [](NodeContext& ctx) -> std::unique_ptr<InPort> { return std::make_unique<TypedIn<T>>(ctx.input<T>()); };
  }
  template <class Get, class Ref>
  Builder& real(const std::string& name, const std::string& unit, Get get, Ref ref) {
    t.fields.push_back({name, VarType::Real, unit,
                        [get](const void* s) { return static_cast<double>(get(*static_cast<const T*>(s))); },
                        [ref](void* s, double v) { ref(*static_cast<T*>(s)) = v; }});
    return *this;
  }
  template <class Acc>
  Builder& vec3(const std::string& name, const std::string& unit, Acc acc) {
    real(name + ".x", unit, [acc](const T& s) { return acc(const_cast<T&>(s)).x(); },
         [acc](T& s) -> double& { return acc(s).x(); });
    real(name + ".y", unit, [acc](const T& s) { return acc(const_cast<T&>(s)).y(); },
         [acc](T& s) -> double& { return acc(s).y(); });
    real(name + ".z", unit, [acc](const T& s) { return acc(const_cast<T&>(s)).z(); },
         [acc](T& s) -> double& { return acc(s).z(); });
    return *this;
  }
  template <class Get, class Set>
  Builder& integer(const std::string& name, double lo, double hi, Get get, Set set) {
    t.fields.push_back({name, VarType::Integer, "",
                        [get](const void* s) { return static_cast<double>(get(*static_cast<const T*>(s))); },
                        [set](void* s, double v) { set(*static_cast<T*>(s), v); }, lo, hi});
    return *this;
  }
  template <class Get, class Set>
  Builder& boolean(const std::string& name, Get get, Set set) {
    t.fields.push_back({name, VarType::Boolean, "",
                        [get](const void* s) { return get(*static_cast<const T*>(s)) ? 1.0 : 0.0; },
                        [set](void* s, double v) { set(*static_cast<T*>(s), v != 0.0); }});
    return *this;
  }
  template <class SetKey>
  Builder& writable(SetKey set_key) {
    t.writable = true;
    t.output = [set_key](NodeContext& ctx) -> std::unique_ptr<OutPort> {
      return std::make_unique<TypedOut<T>>(ctx.output<T>(), set_key);
    };
    return *this;
  }
};

#define AAR_REAL(T, f, unit) real(#f, unit, [](const T& s) { return s.f(); }, [](T& s) -> double& { return s.f(); })
#define AAR_VEC3(T, f, unit) vec3(#f, unit, [](T& s) -> msg::Vec3& { return s.f(); })

std::vector<Topic> make_topics() {
  using msg::DrogueState;
  using msg::GuidanceCommand;
  using msg::ReceiverState;
  using msg::RelativeMeasurement;
  using msg::TankerState;
  std::vector<Topic> v;
  v.push_back(Builder<DrogueState>("DrogueState")
                  .AAR_VEC3(DrogueState, position_d, "m")
                  .AAR_VEC3(DrogueState, velocity_d, "m/s")
                  .AAR_VEC3(DrogueState, position_ned, "m")
                  .AAR_VEC3(DrogueState, velocity_ned, "m/s")
                  .AAR_VEC3(DrogueState, origin_ned, "m")
                  .AAR_VEC3(DrogueState, mount_ned, "m")
                  .AAR_REAL(DrogueState, mount_tension, "N")
                  .AAR_VEC3(DrogueState, bow_wave_force, "N")
                  .integer("receiver_id", 0, 65535, [](const DrogueState& s) { return s.receiver_id(); },
                           [](DrogueState& s, double v) { s.receiver_id(static_cast<uint16_t>(v)); })
                  .t);
  v.push_back(Builder<ReceiverState>("ReceiverState")
                  .integer("drogue_id", 0, 65535, [](const ReceiverState& s) { return s.drogue_id(); },
                           [](ReceiverState& s, double v) { s.drogue_id(static_cast<uint16_t>(v)); })
                  .AAR_VEC3(ReceiverState, position_ned, "m")
                  .AAR_VEC3(ReceiverState, velocity_ned, "m/s")
                  .AAR_VEC3(ReceiverState, euler, "rad")
                  .AAR_VEC3(ReceiverState, body_rates, "rad/s")
                  .AAR_REAL(ReceiverState, airspeed, "m/s")
                  .AAR_REAL(ReceiverState, alpha, "rad")
                  .AAR_REAL(ReceiverState, beta, "rad")
                  .AAR_VEC3(ReceiverState, probe_ned, "m")
                  .AAR_VEC3(ReceiverState, probe_velocity_ned, "m/s")
                  .AAR_VEC3(ReceiverState, forebody_ned, "m")
                  .AAR_VEC3(ReceiverState, probe_d, "m")
                  .AAR_REAL(ReceiverState, throttle, "1")
                  .AAR_VEC3(ReceiverState, surfaces, "rad")
                  .t);
  v.push_back(Builder<TankerState>("TankerState")
                  .AAR_VEC3(TankerState, position_ned, "m")
                  .AAR_VEC3(TankerState, velocity_ned, "m/s")
                  .AAR_VEC3(TankerState, euler, "rad")
                  .AAR_REAL(TankerState, mass, "kg")
                  .AAR_REAL(TankerState, span, "m")
                  .AAR_REAL(TankerState, airspeed, "m/s")
                  .t);
  v.push_back(Builder<RelativeMeasurement>("RelativeMeasurement")
                  .boolean("valid", [](const RelativeMeasurement& s) { return s.valid(); },
                           [](RelativeMeasurement& s, bool b) { s.valid(b); })
                  .boolean("fresh", [](const RelativeMeasurement& s) { return s.fresh(); },
                           [](RelativeMeasurement& s, bool b) { s.fresh(b); })
                  .AAR_REAL(RelativeMeasurement, measured_time, "s")
                  .AAR_VEC3(RelativeMeasurement, relative_d, "m")
                  .AAR_VEC3(RelativeMeasurement, sigma_d, "m")
                  .AAR_VEC3(RelativeMeasurement, probe_d, "m")
                  .AAR_VEC3(RelativeMeasurement, drogue_d, "m")
                  .writable([](RelativeMeasurement& s, uint32_t key) { s.receiver_id(static_cast<uint16_t>(key)); })
                  .t);
  v.push_back(Builder<GuidanceCommand>("GuidanceCommand")
                  .AAR_VEC3(GuidanceCommand, probe_reference_d, "m")
                  .AAR_VEC3(GuidanceCommand, probe_velocity_reference_d, "m/s")
                  .integer("phase", msg::PHASE_STANDBY, msg::PHASE_DONE, [](const GuidanceCommand& s) { return static_cast<int>(s.phase()); },
                           [](GuidanceCommand& s, double v) { s.phase(static_cast<msg::GuidancePhase>(static_cast<int>(v))); })
                  .integer("attempt", 0, 2147483647, [](const GuidanceCommand& s) { return s.attempt(); },
                           [](GuidanceCommand& s, double v) { s.attempt(static_cast<uint32_t>(v)); })
                  .writable([](GuidanceCommand& s, uint32_t key) { s.receiver_id(static_cast<uint16_t>(key)); })
                  .t);
  return v;
}
#undef AAR_REAL
#undef AAR_VEC3

}  // namespace

const Field* Topic::field(const std::string& n) const {
  for (const auto& f : fields)
    if (f.name == n) return &f;
  return nullptr;
}

const std::vector<Topic>& topics() {
  static const std::vector<Topic> t = make_topics();
  return t;
}

const Topic* topic(const std::string& name) {
  for (const auto& t : topics())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace aar::fmu
