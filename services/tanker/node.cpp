// Tanker participant: translation between IDL samples and the hose-drogue model.
#include "node.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "aar/convert.h"
#include "aar/physics/bow_wave.h"
#include "aar/physics/isa.h"

namespace aar::tanker {

using Eigen::Vector3d;

namespace {

std::string fmt3(const Vector3d& v) {
  std::ostringstream o;
  o.precision(6);
  o << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return o.str();
}

Integrator integrator_from(const std::string& s) {
  if (s == "bdf") return Integrator::Bdf;
  if (s == "adams_newton") return Integrator::Adams;
  return Integrator::AdamsFixedPoint;
}

}  // namespace

Vector3d TankerNode::tanker_ned(double t) const { return {speed_ * t, 0.0, -altitude_}; }

void TankerNode::declare(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  wind_in_ = &ctx.input<msg::WindSample>();
  for (uint16_t id : sc.drogue_ids()) wind_in_->expect(wind_key(msg::BODY_DROGUE, id));
  receiver_in_ = &ctx.input<msg::ReceiverState>();
  for (uint16_t rid : sc.receiver_ids()) receiver_in_->expect(rid);
  tanker_out_ = &ctx.output<msg::TankerState>();
  tanker_out_->produces(1);
  drogue_out_ = &ctx.output<msg::DrogueState>();
  for (uint16_t id : sc.drogue_ids()) drogue_out_->produces(id);
}

void TankerNode::configure(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  speed_ = sc.get<double>("tanker.speed_mps");
  altitude_ = sc.get<double>("tanker.altitude_m");
  mass_ = sc.get<double>("tanker.mass_kg");
  span_ = sc.get<double>("tanker.span_m");
  bow_wave_ = sc.get<bool>("tanker.bow_wave");
  bow_scale_ = sc.get<double>("tanker.bow_wave_scale");
  max_wind_ = sc.get<double>("tanker.max_wind_mps");
  clearance_ = sc.get<double>("tanker.hose_clearance_m");
  settle_first_ = sc.get<bool>("tanker.settle_in_first_wind");
  const double rtol = sc.get<double>("tanker.rtol"), atol = sc.get<double>("tanker.atol");
  // Absolute tolerance of the hose's angular rates: tanker.rate_atol, or tanker.atol (like
  // the angles) when it is 0, the default.
  const double rate_atol_key = sc.get<double>("tanker.rate_atol");
  const double rate_atol = rate_atol_key > 0 ? rate_atol_key : atol;
  const auto method = integrator_from(sc.get<std::string>("tanker.integrator"));

  const physics::IsaState atm = physics::isa(altitude_);
  FlightCondition cond;
  cond.speed_mps = speed_;
  cond.density_kgpm3 = atm.density;
  cond.viscosity_pas = physics::dynamic_viscosity(atm.temperature);
  cond.gravity_mps2 = physics::kGravity;


  for (uint16_t id : sc.drogue_ids()) {
    const std::string k = "tanker.drogues[" + std::to_string(sc.drogue_index(id)) + "].";
    HoseParams p;
    p.links = sc.get<int>(k + "links");
    p.hose_length_m = sc.get<double>(k + "hose_length_m");
    p.line_density_kgpm = sc.get<double>(k + "hose_line_density_kgpm");
    p.hose_diameter_m = sc.get<double>(k + "hose_diameter_m");
    p.drogue_mass_kg = sc.get<double>(k + "drogue_mass_kg");
    p.drogue_radius_m = sc.get<double>(k + "drogue_radius_m");
    p.drogue_cd = sc.get<double>(k + "drogue_cd");
    p.drogue_drag_factor = sc.get<double>(k + "drogue_drag_factor");
    p.hose_normal_drag_factor = sc.get<double>(k + "hose_normal_drag_factor");
    p.drogue_wind_force = sc.get<std::string>(k + "drogue_wind_force") == "relative_wind"
                              ? DrogueWindForce::RelativeWind
                              : DrogueWindForce::Identified;
    p.drogue_side_force_slope = sc.get<double>(k + "drogue_side_force_slope");
    Drogue d;
    d.id = id;
    d.mount_T = scenario_vec3(sc, k + "mount_m");
    try {
      d.model = std::make_unique<HoseModel>(p, cond, d.mount_T, rtol, atol, method);
      d.model->set_rate_tolerance(rate_atol);
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(sc.origin() + ": " + k + "*: " + e.what());
    }
    drogues_.push_back(std::move(d));
  }
  for (uint16_t rid : sc.receiver_ids()) {
    const int did = sc.get<int>("receivers[" + std::to_string(sc.receiver_index(rid)) + "].drogue");
    for (auto& d : drogues_) {
      if (d.id == did) d.receiver_id = rid;
    }
  }
  ctx.log().info("tanker: V_T {} m/s, h_T {} m, rho {:.4f} kg/m^3, mu {:.4e} Pa s, {} drogue(s), "
                 "CVODE {} rtol {} atol {} (rates {})",
                 speed_, altitude_, cond.density_kgpm3, cond.viscosity_pas, drogues_.size(),
                 sc.get<std::string>("tanker.integrator"), rtol, atol, rate_atol);
}

void TankerNode::initialize(NodeContext& ctx) {
  for (auto& d : drogues_) {
    // Undisturbed equilibrium in still air: the drogue frame's origin (paper section 2.1;
    // README "Architecture", Frames).
    const Eigen::VectorXd x0 = d.model->equilibrium(HoseInputs{});
    d.model->set_state(x0, 0.0);
    d.origin_T = d.model->positions(x0).back();
    d.equilibrium_angle = d.model->chord_angle(x0);
    const auto snap = d.model->snapshot(HoseInputs{});
    ctx.log().info("drogue {}: equilibrium chord angle {:.3f} deg, drogue at {} m from the mount "
                   "(tanker axes), mount tension {:.1f} N, receiver {}",
                   d.id, d.equilibrium_angle * 180.0 / M_PI, fmt3(d.origin_T - d.mount_T),
                   snap.tension_N.front(), d.receiver_id);
  }
  publish(ctx, 0.0);
}

namespace {
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
}  // namespace

void TankerNode::step(NodeContext& ctx, const StepInfo& s) {
  const auto c0 = std::chrono::steady_clock::now();
  const double tc0 = thread_cpu_s();
  const Vector3d p_tanker = tanker_ned(s.t);
  for (auto& d : drogues_) {
    const int n = d.model->links();
    const msg::WindSample& ws = wind_in_->at(wind_key(msg::BODY_DROGUE, d.id), s.k);
    if (ws.points().empty()) {
      throw InputError("WindSample(BODY_DROGUE, " + std::to_string(d.id) + ") stamped " +
                       std::to_string(s.k) + " has no points; the atmosphere must send at least one");
    }
    HoseInputs in;
    for (size_t i = 0; i < ws.points().size(); ++i) {
      const Vector3d w = from_msg(ws.points()[i].wind_ned());
      if (!w.allFinite() || w.norm() > max_wind_) {
        throw InputError("WindSample(BODY_DROGUE, " + std::to_string(d.id) + ") stamped " +
                         std::to_string(s.k) + ", point " + std::to_string(i) + ": wind " + fmt3(w) +
                         " m/s is " + (w.allFinite() ? "faster than tanker.max_wind_mps" : "not finite") +
                         "; check the atmosphere service");
      }
    }
    const auto& pts = ws.points();
    if (static_cast<int>(pts.size()) >= n + 1) {
      in.drogue_wind_T = from_msg(pts[0].wind_ned());
      for (int i = 1; i <= n; ++i) in.wind_T.push_back(from_msg(pts[i].wind_ned()));
    } else {
      in.wind_T = {from_msg(pts[0].wind_ned())};
    }
    if (s.k == 0 && settle_first_) {
      // Start in equilibrium with the first wind the atmosphere sends (no startup
      // transient: the hose would otherwise ring for about a minute, damping ratio 0.07).
      const Vector3d p0 = d.model->positions(d.model->state()).back();
      d.model->set_state(d.model->equilibrium(in), s.t);
      ctx.log().info("drogue {}: settled into the wind of step 0: drogue moved by {} m", d.id,
                     fmt3(d.model->positions(d.model->state()).back() - p0));
    }
    // Node positions at the start of the step (the clearance check and the bow-wave force
    // need positions only: no derivative evaluation).
    const std::vector<Vector3d> p_before = d.model->positions(d.model->state());
    if (d.receiver_id != 0) {
      const msg::ReceiverState& rs = receiver_in_->at(d.receiver_id, s.k);
      const Vector3d fb = from_msg(rs.forebody_ned()), cg = from_msg(rs.position_ned());
      const Vector3d tip = from_msg(rs.probe_ned()), tip_v = from_msg(rs.probe_velocity_ned());
      const Vector3d euler = from_msg(rs.euler());
      const std::string where = "ReceiverState(" + std::to_string(d.receiver_id) + ") stamped " +
                                std::to_string(s.k);
      const bool finite = fb.allFinite() && cg.allFinite() && from_msg(rs.velocity_ned()).allFinite() &&
                          tip.allFinite() && tip_v.allFinite() && euler.allFinite();
      if (!finite) {
        // PROTOCOL.md: a non-finite ReceiverState means "this receiver is lost".
        if (!d.receiver_lost) {
          ctx.log().warn("drogue {}: {} is not finite: receiver lost, no bow wave and no contact from it "
                         "from t = {:.2f} s", d.id, where, s.t);
          d.receiver_lost = true;
        }
        if (d.contact.lose(s.t)) ctx.log().info("drogue {}: {}", d.id, d.contact.event());
      } else {
        if (d.receiver_lost) {
          ctx.log().info("drogue {}: {} is finite again at t = {:.2f} s", d.id, where, s.t);
          d.receiver_lost = false;
        }
        const Vector3d fb_T = fb - p_tanker;
        // Hose strike: the forebody point within the clearance of a hose node. The hose
        // model has no contact with the airframe, so what follows is not physical; the
        // strike is an outcome of the run (tanker_summary.json, summary.json), like a
        // departure, and the run goes on.
        for (int i = 1; i <= n; ++i) {
          const double dist = (p_before[i] - fb_T).norm();
          if (dist < clearance_) {
            if (d.strike.steps == 0) {
              d.strike.t_first = s.t;
              d.strike.node = i;
              d.strike.min_dist = dist;
              ctx.log().warn("drogue {}: HOSE STRIKE at t = {:.2f} s: {}: the receiver's forebody point {} (NED) is "
                             "{:.3f} m from hose node {} (< tanker.hose_clearance_m = {} m); recorded as an "
                             "outcome (tanker_summary.json), the run goes on",
                             d.id, s.t, where, fmt3(fb), dist, i, clearance_);
            }
            d.strike.min_dist = std::min(d.strike.min_dist, dist);
            ++d.strike.steps;
            break;
          }
        }
        const Vector3d tip_T = tip - p_tanker;
        if (d.contact.update(s.t, tip_T, fb_T, p_before.back())) {
          ctx.log().info("drogue {}: {}", d.id, d.contact.event());
        }
        set_contact_inputs(d.contact, bow_wave_, bow_scale_, fb_T, body_to_ned(euler), tip_T,
                                   tip_v - Vector3d(speed_, 0.0, 0.0), s.t, in);
      }
    }
    // The same expression as HoseModel::loads()' bow-wave force.
    d.last_bow_T = in.forebody_T
                       ? Vector3d(in.bow_wave_scale *
                                  (in.forebody_R_TB * physics::bow_wave_force(in.forebody_R_TB.transpose() *
                                                                              (p_before.back() - *in.forebody_T))))
                       : Vector3d::Zero();
    try {
      d.model->advance(s.t + s.dt, in);
    } catch (const std::exception& e) {
      throw std::runtime_error("drogue " + std::to_string(d.id) + ", step " + std::to_string(s.k) +
                               ": " + e.what());
    }
  }
  publish(ctx, s.t + s.dt);
  cpu_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  thread_cpu_s_ += thread_cpu_s() - tc0;
  ++steps_;
}

void TankerNode::publish(NodeContext& /*ctx*/, double t_out) {
  const Vector3d p_tanker = tanker_ned(t_out);
  const Vector3d v_tanker(speed_, 0.0, 0.0);
  msg::TankerState ts;
  ts.tanker_id(1);
  ts.position_ned(to_msg(p_tanker));
  ts.velocity_ned(to_msg(v_tanker));
  ts.euler(to_msg(Vector3d::Zero()));
  ts.mass(mass_);
  ts.span(span_);
  ts.airspeed(speed_);
  tanker_out_->write(ts);
  for (auto& d : drogues_) {
    HoseInputs none;
    const HoseSnapshot snap = d.model->snapshot(none);
    const Vector3d p = snap.p_T.back(), v = snap.v_T.back();
    const double tension = snap.tension_N.front();
    if (!p.allFinite() || !v.allFinite() || !std::isfinite(tension)) {
      throw std::runtime_error("drogue " + std::to_string(d.id) + ": the hose state is not finite at t = " +
                               std::to_string(t_out) + " s (refusing to publish NaN)");
    }
    msg::DrogueState ds;
    ds.drogue_id(d.id);
    ds.position_d(to_msg(p - d.origin_T));
    ds.velocity_d(to_msg(v));
    ds.position_ned(to_msg(p_tanker + p));
    ds.velocity_ned(to_msg(v_tanker + v));
    ds.origin_ned(to_msg(p_tanker + d.origin_T));
    ds.mount_ned(to_msg(p_tanker + d.mount_T));
    std::vector<msg::Vec3> nodes;
    nodes.reserve(snap.p_T.size() - 1);
    for (size_t i = 1; i < snap.p_T.size(); ++i) nodes.push_back(to_msg(p_tanker + snap.p_T[i]));
    ds.hose_nodes_ned(nodes);
    ds.mount_tension(tension);
    ds.bow_wave_force(to_msg(d.last_bow_T));
    ds.receiver_id(d.receiver_id);
    drogue_out_->write(ds);
  }
}

void TankerNode::finish(NodeContext& ctx, bool completed) {
  nlohmann::json j;
  j["completed"] = completed;
  j["steps"] = steps_;
  j["cpu_ms_per_step"] = steps_ ? 1e3 * cpu_s_ / steps_ : 0.0;  // wall time in step()
  j["thread_cpu_us_per_step"] = steps_ ? 1e6 * thread_cpu_s_ / steps_ : 0.0;  // CPU time in step()
  for (const auto& d : drogues_) {
    nlohmann::json e;
    e["id"] = d.id;
    e["receiver_id"] = d.receiver_id;
    e["equilibrium_chord_angle_deg"] = d.equilibrium_angle * 180.0 / M_PI;
    e["origin_T_m"] = {d.origin_T.x(), d.origin_T.y(), d.origin_T.z()};
    const auto st = d.model->stats();
    e["captures"] = d.contact.captures();
    e["passes"] = d.contact.passes();
    if (d.strike.steps > 0) {
      e["hose_strike"] = {{"t_s", d.strike.t_first}, {"node", d.strike.node},
                          {"min_distance_m", d.strike.min_dist}, {"steps", d.strike.steps},
                          {"clearance_m", clearance_}};
    } else {
      e["hose_strike"] = nullptr;
    }
    e["cvode_steps"] = st.steps;
    e["rhs_evaluations"] = st.rhs_evals;
    e["cvode_err_test_fails"] = st.err_test_fails;
    e["cvode_nonlin_iters"] = st.nonlin_iters;
    e["cvode_nonlin_conv_fails"] = st.nonlin_conv_fails;
    e["cvode_last_order"] = st.last_order;
    e["cvode_last_step_s"] = st.last_step;
    ctx.log().info("drogue {}: CVODE per step: {:.2f} internal steps, {:.2f} RHS evaluations, {:.3f} "
                   "error test failures, {:.2f} nonlinear iterations, {:.3f} convergence failures",
                   d.id, double(st.steps) / std::max<uint32_t>(steps_, 1),
                   double(st.rhs_evals) / std::max<uint32_t>(steps_, 1),
                   double(st.err_test_fails) / std::max<uint32_t>(steps_, 1),
                   double(st.nonlin_iters) / std::max<uint32_t>(steps_, 1),
                   double(st.nonlin_conv_fails) / std::max<uint32_t>(steps_, 1));
    j["drogues"].push_back(e);
  }
  ctx.log().info("tanker: {} steps, {:.3f} ms per step in step() (wall), {:.1f} us thread CPU per step",
                 steps_, steps_ ? 1e3 * cpu_s_ / steps_ : 0.0, steps_ ? 1e6 * thread_cpu_s_ / steps_ : 0.0);
  if (!ctx.run_dir().empty()) {
    std::ofstream(ctx.run_dir() / "tanker_summary.json") << j.dump(2) << "\n";
  }
}

}  // namespace aar::tanker
