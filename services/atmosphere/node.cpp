#include "node.h"

#include <aar/convert.h>
#include <aar/physics/isa.h>
#include <aar/receiver_lost.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace aar::atmosphere {

namespace {

std::string fmt3(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

std::string where(const char* topic, uint16_t id, uint32_t k) {
  return std::string(topic) + " body id " + std::to_string(id) + " stamped " + std::to_string(k);
}

// Throws InputError unless p is a finite position within the model's range.
void check_position(const Eigen::Vector3d& p, const char* field, const char* topic, uint16_t id,
                    uint32_t k) {
  if (!p.allFinite())
    throw InputError(where(topic, id, k) + ": " + field + " " + fmt3(p) +
                     " is not finite; the writer of " + topic + " produced NaN/Inf (check its model)");
  if (p.cwiseAbs().maxCoeff() > 1e7 || -p.z() < -500.0 || -p.z() > 20000.0)
    throw InputError(where(topic, id, k) + ": " + field + " " + fmt3(p) +
                     " m is absurd (|coordinate| > 1e7 m or altitude outside [-500, 20000] m)");
}

void check_velocity(const Eigen::Vector3d& v, const char* field, const char* topic, uint16_t id,
                    uint32_t k) {
  if (!v.allFinite() || v.cwiseAbs().maxCoeff() > 1e4)
    throw InputError(where(topic, id, k) + ": " + field + " " + fmt3(v) +
                     " m/s is not finite or absurd (> 1e4 m/s)");
}

}  // namespace

AtmosphereConfig config_from_scenario(const Scenario& sc) {
  AtmosphereConfig c;
  c.prevailing_ned = scenario_vec3(sc, "atmosphere.prevailing_wind_ned_mps");
  const std::string level = sc.get<std::string>("atmosphere.turbulence.level");
  try {
    c.level = parse_level(level);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(sc.origin() + ": key 'atmosphere.turbulence.level': " + e.what());
  }
  c.sigma_mps = sc.get<double>("atmosphere.turbulence.sigma_mps");
  c.rates = sc.get<bool>("atmosphere.turbulence.rates");
  c.seed = sc.get<uint64_t>("atmosphere.turbulence.seed");
  c.receiver_span_m = sc.get<double>("atmosphere.turbulence.receiver_span_m");
  c.lane_spacing_m = sc.get<double>("atmosphere.turbulence.lane_spacing_m");
  c.grid_m = sc.get<double>("atmosphere.turbulence.grid_m");
  c.turbulence_altitude_m = sc.get<double>("tanker.altitude_m");
  c.tanker_x0_m = 0.0;
  c.tanker_speed_mps = sc.get<double>("tanker.speed_mps");
  c.gust.enabled = sc.get<bool>("atmosphere.gust.enabled");
  c.gust.start_s = sc.get<double>("atmosphere.gust.start_s");
  c.gust.length_m = scenario_vec3(sc, "atmosphere.gust.length_m");
  c.gust.amplitude_mps = scenario_vec3(sc, "atmosphere.gust.amplitude_mps");
  c.wake.enabled = sc.get<bool>("atmosphere.wake.enabled");
  c.wake.scale = sc.get<double>("atmosphere.wake.scale");
  c.wake.min_core_m = sc.get<double>("atmosphere.wake.min_core_m");
  c.wake.origin_T = scenario_vec3(sc, "atmosphere.wake.origin_m");
  return c;
}

Eigen::Vector3d nominal_tanker(const Scenario& sc) {
  return {0.0, 0.0, -sc.get<double>("tanker.altitude_m")};
}

Eigen::Vector3d nominal_receiver(const Scenario& sc, uint16_t receiver_id) {
  const std::string base = "receivers[" + std::to_string(sc.receiver_index(receiver_id)) + "]";
  const auto drogue = static_cast<uint16_t>(sc.get<int>(base + ".drogue"));
  return nominal_drogue_ned(sc, drogue) + scenario_vec3(sc, base + ".start_d_m") -
         scenario_vec3(sc, base + ".probe_b_m");
}

void AtmosphereNode::declare(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  tanker_in_ = &ctx.input<msg::TankerState>();
  tanker_in_->expect(1);
  drogue_in_ = &ctx.input<msg::DrogueState>();
  for (auto id : sc.drogue_ids()) drogue_in_->expect(id);
  receiver_in_ = &ctx.input<msg::ReceiverState>();
  for (auto id : sc.receiver_ids()) receiver_in_->expect(id);
  out_ = &ctx.output<msg::WindSample>();
  for (auto id : sc.drogue_ids()) out_->produces(wind_key(msg::BODY_DROGUE, id));
  for (auto id : sc.receiver_ids()) out_->produces(wind_key(msg::BODY_RECEIVER, id));
}

void AtmosphereNode::configure(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  model_ = std::make_unique<AtmosphereModel>(config_from_scenario(sc));
  drogue_ids_ = sc.drogue_ids();
  receiver_ids_ = sc.receiver_ids();
  const std::string bodies = sc.get<std::string>("atmosphere.turbulence.bodies");
  turbulent_drogues_ = bodies != "receivers";
  turbulent_receivers_ = bodies != "drogues";
  if (bodies != "all")
    ctx.log().warn("atmosphere: atmosphere.turbulence.bodies = {}: only the {} fly through the turbulence "
                   "(an attribution study, not the paper's condition)",
                   bodies, bodies);
  nominal_tanker_.p_ned = nominal_tanker(sc);
  nominal_tanker_.airspeed = sc.get<double>("tanker.speed_mps");
  nominal_tanker_.mass = sc.get<double>("tanker.mass_kg");
  nominal_tanker_.span = sc.get<double>("tanker.span_m");
  ctx.log().info("atmosphere: seed atmosphere.turbulence.seed = {}; {}", model_->config().seed,
                 model_->describe());
  ctx.log().info("atmosphere: {} drogue(s), {} receiver(s); wake circulation at the nominal "
                 "condition {:.2f} m^2/s",
                 drogue_ids_.size(), receiver_ids_.size(), model_->circulation(nominal_tanker_));
}

msg::WindPoint AtmosphereNode::point(double t, const Eigen::Vector3d& p, const TankerPose& tk,
                                     bool rates, const char* topic, uint16_t id, uint32_t k, bool turbulent,
                                     NodeContext* outside_ok) {
  PointAir a;
  try {
    a = model_->at(t, p, tk, rates, turbulent);
  } catch (const std::out_of_range& e) {
    // A receiver kilometres from the tanker (one that departed and flew on, its guidance
    // having stopped: issue of the envelope) is outside the frozen turbulence field, which
    // covers history_m behind the most forward point. Its air is then ISA + prevailing
    // wind + gust + wake without turbulence, said once; the drogues never leave the field.
    if (!outside_ok) throw InputError(where(topic, id, k) + ": cannot evaluate the air at " + fmt3(p) + ": " + e.what());
    if (outside_field_.emplace(id, t).second)
      outside_ok->log().warn("atmosphere: receiver {} at {} (t = {:.3f} s) is outside the turbulence field ({}); "
                             "its air from now on has no turbulence while it stays outside (a receiver this far "
                             "from the tanker has left the experiment: see its guidance's departure)",
                             id, fmt3(p), t, e.what());
    try {
      a = model_->at(t, p, tk, rates, /*with_turbulence=*/false);
    } catch (const std::exception& e2) {
      throw InputError(where(topic, id, k) + ": cannot evaluate the air at " + fmt3(p) + ": " + e2.what());
    }
  } catch (const std::exception& e) {
    throw InputError(where(topic, id, k) + ": cannot evaluate the air at " + fmt3(p) + ": " + e.what());
  }
  msg::WindPoint w;
  w.position_ned(to_msg(p));
  w.wind_ned(to_msg(a.wind_ned));
  w.turb_rates(to_msg(a.turb_rates));
  w.density(a.density);
  w.temperature(a.temperature);
  w.speed_of_sound(a.speed_of_sound);
  return w;
}

void AtmosphereNode::initialize(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  for (auto id : drogue_ids_) {
    msg::WindSample ws;
    ws.kind(msg::BODY_DROGUE);
    ws.body_id(id);
    ws.points().push_back(point(0.0, nominal_drogue_ned(sc, id), nominal_tanker_, false,
                                "aar/DrogueState", id, 0, turbulent_drogues_));
    out_->write(ws);
  }
  for (auto id : receiver_ids_) {
    msg::WindSample ws;
    ws.kind(msg::BODY_RECEIVER);
    ws.body_id(id);
    ws.points().push_back(point(0.0, nominal_receiver(sc, id), nominal_tanker_, true,
                                "aar/ReceiverState", id, 0, turbulent_receivers_));
    out_->write(ws);
  }
}

template <class T>
void AtmosphereNode::warn_unknown(NodeContext& ctx, const Input<T>& in, uint32_t k, const char* what) {
  const auto& exp = in.expected();
  for (const T* s : in.all_at(k)) {
    const uint32_t key = TopicTraits<T>::key(*s);
    if (std::find(exp.begin(), exp.end(), key) != exp.end()) continue;
    if (!warned_.insert({TopicTraits<T>::name, key}).second) continue;
    std::string known;
    for (auto e : exp) known += (known.empty() ? "" : ", ") + std::to_string(e);
    ctx.log().warn("ignored {} for unknown {} id {} (first at stamp {}): the scenario's {} ids are "
                   "[{}]; check the writer's vehicle id or add the body to the scenario",
                   TopicTraits<T>::name, what, key, k, what, known);
  }
}

void AtmosphereNode::step(NodeContext& ctx, const StepInfo& s) {
  warn_unknown(ctx, *tanker_in_, s.k, "tanker");
  warn_unknown(ctx, *drogue_in_, s.k, "drogue");
  warn_unknown(ctx, *receiver_in_, s.k, "receiver");

  const double dt = s.dt, t1 = s.t + dt;  // outputs describe t_{k+1}
  const msg::TankerState& ts = tanker_in_->at(1, s.k);
  const char* tt = "aar/TankerState";
  const Eigen::Vector3d vt = from_msg(ts.velocity_ned());
  check_position(from_msg(ts.position_ned()), "position_ned", tt, 1, s.k);
  check_velocity(vt, "velocity_ned", tt, 1, s.k);
  if (!(ts.airspeed() > 1.0 && ts.airspeed() < 1e4) || !(ts.mass() > 0 && ts.mass() < 1e7) ||
      !(ts.span() > 0 && ts.span() < 1e3))
    throw InputError(where(tt, 1, s.k) + ": airspeed " + std::to_string(ts.airspeed()) + " m/s, mass " +
                     std::to_string(ts.mass()) + " kg, span " + std::to_string(ts.span()) +
                     " m: each must be positive and finite (the wake needs them)");
  TankerPose tk;
  tk.p_ned = from_msg(ts.position_ned()) + vt * dt;
  tk.airspeed = ts.airspeed();
  tk.mass = ts.mass();
  tk.span = ts.span();
  try {
    last_gamma_ = model_->circulation(tk);
  } catch (const std::exception& e) {
    throw InputError(where(tt, 1, s.k) + ": " + e.what());
  }

  const char* dtp = "aar/DrogueState";
  for (auto id : drogue_ids_) {
    const msg::DrogueState& ds = drogue_in_->at(id, s.k);
    const Eigen::Vector3d p = from_msg(ds.position_ned()), v = from_msg(ds.velocity_ned());
    check_position(p, "position_ned", dtp, id, s.k);
    check_velocity(v, "velocity_ned", dtp, id, s.k);
    if (ds.hose_nodes_ned().size() > 127)
      throw InputError(where(dtp, id, s.k) + ": " + std::to_string(ds.hose_nodes_ned().size()) +
                       " hose nodes; a WindSample holds at most 127 (plus the drogue centre)");
    msg::WindSample ws;
    ws.kind(msg::BODY_DROGUE);
    ws.body_id(id);
    ws.points().reserve(1 + ds.hose_nodes_ned().size());
    ws.points().push_back(point(t1, p + v * dt, tk, false, dtp, id, s.k, turbulent_drogues_));
    for (const auto& n : ds.hose_nodes_ned()) {
      const Eigen::Vector3d pn = from_msg(n);
      check_position(pn, "hose_nodes_ned[]", dtp, id, s.k);
      ws.points().push_back(point(t1, pn + vt * dt, tk, false, dtp, id, s.k, turbulent_drogues_));
    }
    out_->write(ws);
  }

  const char* rtp = "aar/ReceiverState";
  for (auto id : receiver_ids_) {
    const msg::ReceiverState& rs = receiver_in_->at(id, s.k);
    if (!receiver_state_finite(rs)) {
      // A lost receiver (idl/PROTOCOL.md): the air is not evaluated; one point with zero
      // wind and rates, position NaN, ISA at the tanker's altitude.
      if (lost_.insert(id).second)
        ctx.log().warn("atmosphere: ReceiverState {} stamped {} (t = {:.3f} s) is not finite: the receiver is "
                       "lost; its WindSample holds zero wind from now on",
                       id, s.k, s.t);
      const physics::IsaState air = physics::isa(-tk.p_ned.z());
      msg::WindPoint w;
      w.position_ned(to_msg(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())));
      w.wind_ned(to_msg(Eigen::Vector3d::Zero()));
      w.turb_rates(to_msg(Eigen::Vector3d::Zero()));
      w.density(air.density);
      w.temperature(air.temperature);
      w.speed_of_sound(air.speed_of_sound);
      msg::WindSample ws;
      ws.kind(msg::BODY_RECEIVER);
      ws.body_id(id);
      ws.points().push_back(w);
      out_->write(ws);
      continue;
    }
    const Eigen::Vector3d p = from_msg(rs.position_ned()), v = from_msg(rs.velocity_ned());
    check_position(p, "position_ned", rtp, id, s.k);
    check_velocity(v, "velocity_ned", rtp, id, s.k);
    msg::WindSample ws;
    ws.kind(msg::BODY_RECEIVER);
    ws.body_id(id);
    ws.points().push_back(point(t1, p + v * dt, tk, true, rtp, id, s.k, turbulent_receivers_, &ctx));
    out_->write(ws);
  }
  ++steps_;
}

void AtmosphereNode::finish(NodeContext& ctx, bool completed) {
  ctx.log().info("atmosphere: finished ({}) after {} steps; {} unknown body id(s) ignored; {} receiver(s) lost",
                 completed ? "complete" : "aborted", steps_, warned_.size(), lost_.size());
  if (ctx.run_dir().empty() || !model_) return;
  std::ofstream f(ctx.run_dir() / "atmosphere_summary.json");
  const auto& d = model_->dryden();
  const auto& c = model_->config();
  f << "{\n  \"seed\": " << c.seed << ",\n  \"level\": \""
    << ctx.scenario().get<std::string>("atmosphere.turbulence.level") << "\",\n"
    << "  \"sigma_uvw_mps\": [" << d.sigma_u << ", " << d.sigma_v << ", " << d.sigma_w << "],\n"
    << "  \"scale_length_uvw_m\": [" << d.L_u << ", " << d.L_v << ", " << d.L_w << "],\n"
    << "  \"sigma_p_radps\": " << model_->sigma_p() << ",\n"
    << "  \"wake_circulation_m2ps\": " << last_gamma_ << ",\n"
    << "  \"wake_scale\": " << c.wake.scale << ",\n"
    << "  \"steps\": " << steps_ << ",\n  \"completed\": " << (completed ? "true" : "false") << ",\n"
    << "  \"unknown_bodies_ignored\": " << warned_.size() << ",\n"
    << "  \"receivers_outside_field\": [";
  bool first = true;
  for (const auto& [rid, t0] : outside_field_) {
    f << (first ? "" : ", ") << "{\"id\": " << rid << ", \"t_s\": " << t0 << "}";
    first = false;
  }
  f << "]\n}\n";
}

}  // namespace aar::atmosphere
