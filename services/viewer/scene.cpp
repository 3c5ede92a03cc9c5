#include "scene.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace aar::viewer {

namespace {
using nlohmann::json;
json v3(const msg::Vec3& v) {
  // Non-finite fields (a lost receiver: idl/PROTOCOL.md) become null.
  auto f = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return json::array({f(v.x()), f(v.y()), f(v.z())});
}
bool finite(const msg::Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }
const char* phase_name(msg::GuidancePhase p) {
  switch (p) {
    case msg::PHASE_STANDBY: return "standby";
    case msg::PHASE_OBSERVE: return "observe";
    case msg::PHASE_APPROACH: return "approach";
    case msg::PHASE_RETREAT: return "retreat";
    case msg::PHASE_HOLD: return "hold";
    case msg::PHASE_DONE: return "done";
  }
  return "?";
}
}  // namespace

void Scene::stamp(const msg::Stamp& h) {
  ++samples_;
  if (h.sim_time() >= t_) {
    t_ = h.sim_time();
    step_ = h.step();
  }
}

void Scene::on(const msg::TankerState& s) {
  stamp(s.header());
  tanker_ = s;
  has_tanker_ = true;
}
void Scene::on(const msg::DrogueState& s) {
  stamp(s.header());
  drogues_[s.drogue_id()] = s;
}
void Scene::on(const msg::ReceiverState& s) {
  stamp(s.header());
  receivers_[s.receiver_id()] = s;
}
void Scene::on(const msg::GuidanceCommand& s) {
  stamp(s.header());
  commands_[s.receiver_id()] = s;
}
void Scene::on(const msg::DockingEvent& s) {
  stamp(s.header());
  events_[s.receiver_id()] = s;
}

void Scene::clear() {
  has_tanker_ = false;
  drogues_.clear();
  receivers_.clear();
  commands_.clear();
  events_.clear();
  t_ = 0;
  step_ = 0;
  samples_ = 0;
}

std::string Scene::frame(const std::string& source, const std::string& extra) const {
  json f;
  f["t"] = t_;
  f["step"] = step_;
  f["source"] = source;
  f["tanker"] = has_tanker_ ? json{{"p", v3(tanker_.position_ned())}, {"euler", v3(tanker_.euler())}} : json(nullptr);
  f["drogues"] = json::array();
  for (const auto& [id, d] : drogues_) {
    json hose = json::array();
    for (const auto& n : d.hose_nodes_ned()) hose.push_back(v3(n));
    f["drogues"].push_back({{"id", id}, {"p", v3(d.position_ned())}, {"p_d", v3(d.position_d())},
                            {"origin", v3(d.origin_ned())}, {"mount", v3(d.mount_ned())}, {"hose", hose}});
  }
  f["receivers"] = json::array();
  for (const auto& [id, r] : receivers_) {
    json j{{"id", id}, {"drogue", r.drogue_id()}, {"p", v3(r.position_ned())}, {"euler", v3(r.euler())},
           {"probe", v3(r.probe_ned())}, {"probe_d", v3(r.probe_d())}, {"lost", !finite(r.position_ned())}};
    auto d = drogues_.find(r.drogue_id());
    if (d != drogues_.end() && finite(r.probe_d())) {
      const auto& pd = d->second.position_d();
      j["err_d"] = {pd.x() - r.probe_d().x(), pd.y() - r.probe_d().y(), pd.z() - r.probe_d().z()};
    } else {
      j["err_d"] = nullptr;
    }
    auto rc = rc_.find(id);
    j["rc"] = rc != rc_.end() ? json(rc->second) : json(nullptr);
    auto c = commands_.find(id);
    j["phase"] = c != commands_.end() ? json(phase_name(c->second.phase())) : json(nullptr);
    j["attempt"] = c != commands_.end() ? json(c->second.attempt()) : json(nullptr);
    auto e = events_.find(id);
    j["last"] = e != events_.end()
                    ? json{{"attempt", e->second.attempt()},
                           {"dR", std::isfinite(e->second.radial_error()) ? json(e->second.radial_error()) : json(nullptr)},
                           {"success", e->second.success()}, {"aborted", e->second.aborted()}}
                    : json(nullptr);
    f["receivers"].push_back(j);
  }
  std::string s = f.dump();
  if (!extra.empty()) {
    s.pop_back();
    s += "," + extra + "}";
  }
  return s;
}

}  // namespace aar::viewer
