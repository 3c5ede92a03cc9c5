#include "node.h"

#include "aar/convert.h"

#include <cmath>
#include <string>

#include <iterator>
#include <spdlog/fmt/fmt.h>

#include "aar/physics/isa.h"
#include "aar/receiver_lost.h"
#include "f16_receiver.h"
#include "reduced_receiver.h"

namespace aar::receiver {

namespace {
}  // namespace

void ReceiverNode::declare(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  const uint16_t id = ctx.self().vehicle_id;
  const auto drogue = static_cast<uint16_t>(sc.get<int>("receivers[" + std::to_string(sc.receiver_index(id)) + "].drogue"));
  wind_in_ = &ctx.input<msg::WindSample>();
  wind_in_->expect(wind_key(msg::BODY_RECEIVER, id));
  cmd_in_ = &ctx.input<msg::GuidanceCommand>();
  cmd_in_->expect(id);
  drogue_in_ = &ctx.input<msg::DrogueState>();
  drogue_in_->expect(drogue);
  out_ = &ctx.output<msg::ReceiverState>();
  out_->produces(id);
}

void ReceiverNode::configure(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  log_ = &ctx.log();
  id_ = ctx.self().vehicle_id;
  const size_t i = sc.receiver_index(id_);
  const std::string r = "receivers[" + std::to_string(i) + "].";
  drogue_id_ = static_cast<uint16_t>(sc.get<int>(r + "drogue"));
  speed_ = sc.get<double>("tanker.speed_mps");
  const double h = sc.get<double>("tanker.altitude_m");
  ref_limit_ = sc.get<double>(r + "reference_limit_m");
  vel_limit_ = sc.get<double>(r + "velocity_limit_mps");
  nominal_origin_ = nominal_drogue_ned(sc, drogue_id_);
  start_d_ = scenario_vec3(sc, r + "start_d_m");
  ref_d_ = start_d_;
  const Eigen::Vector3d start_probe = nominal_origin_ + start_d_;
  const std::string model = sc.get<std::string>(r + "model");
  const Maneuverability cls = parse_maneuverability(sc.get<std::string>(r + "maneuverability"));
  const aar::physics::IsaState isa = aar::physics::isa(h);
  try {
    if (model == "f16") {
      F16ReceiverConfig c;
      const std::string df = sc.get<std::string>(r + "data_file");
      if (!df.empty()) c.data_file = df;
      c.xcg = sc.get<double>(r + "xcg");
      c.speed_mps = speed_;
      c.altitude_m = h;
      c.air = {isa.density, isa.speed_of_sound};
      c.probe_b = scenario_vec3(sc, r + "probe_b_m");
      c.forebody_b = scenario_vec3(sc, r + "forebody_b_m");
      c.start_probe_ned = start_probe;
      c.autopilot.cls = cls;
      c.autopilot.max_position_error = sc.get<double>(r + "autopilot.max_position_error_m");
      c.autopilot.max_integral = sc.get<double>(r + "autopilot.max_integral_ms");
      const double bw = sc.get<double>(r + "autopilot.reference_bandwidth_rad_s");
      if (bw > 0.0) {
        c.autopilot.custom_reference_model = true;
        c.autopilot.reference_bandwidth = bw;
      }
      c.autopilot.max_command_accel = sc.get<double>(r + "autopilot.max_command_accel_mps2");
      c.autopilot.acceleration_feedforward = sc.get<bool>(r + "autopilot.acceleration_feedforward");
      c.autopilot.reference_accel_feedforward = sc.get<bool>(r + "autopilot.reference_accel_feedforward");
      c.rtol = sc.get<double>(r + "autopilot.rtol");
      model_ = std::make_unique<F16Receiver>(c);
    } else {
      ReducedConfig c;
      const double bw = sc.get<double>(r + "reduced.bandwidth_rad_s");
      c.bandwidth = bw > 0.0 ? bw : class_reference_bandwidth(cls);
      c.damping = sc.get<double>(r + "reduced.damping");
      c.offset_ned = scenario_vec3(sc, r + "reduced.offset_m");
      c.sigma = scenario_vec3(sc, r + "reduced.noise_sigma_m");
      c.bound = scenario_vec3(sc, r + "reduced.noise_bound_m");
      c.tau = sc.get<double>(r + "reduced.noise_tau_s");
      c.seed = sc.get<uint64_t>(r + "reduced.seed");
      c.probe_b = scenario_vec3(sc, r + "probe_b_m");
      c.forebody_b = scenario_vec3(sc, r + "forebody_b_m");
      c.start_probe_ned = start_probe;
      c.start_vel_ned = {speed_, 0.0, 0.0};
      model_ = std::make_unique<ReducedReceiver>(c);
      ctx.log().info("receiver {}: seed {}reduced.seed = {}", id_, r, c.seed);
    }
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::exception& e) {
    throw ScenarioError(sc.origin() + ": " + r + "*: receiver " + std::to_string(id_) + ": " + e.what());
  }
  ctx.log().info("receiver {} (drogue {}): {}", id_, drogue_id_, model_->describe());
  ctx.log().info("receiver {}: start probe at [{:.3f}, {:.3f}, {:.3f}] m NED ({} from the nominal drogue)",
                 id_, start_probe.x(), start_probe.y(), start_probe.z(), r + "start_d_m");
  if (sc.get<bool>(r + "record_csv")) {
    const auto path = ctx.run_dir() / ("receiver-" + std::to_string(id_) + ".csv");
    csv_.open(path);
    if (!csv_) throw ScenarioError(r + "record_csv: cannot write " + path.string());
    csv_ << "t,ref_x,ref_y,ref_z,refv_x,refv_y,refv_z,origin_n,origin_e,origin_d,wind_n,wind_e,wind_d,"
            "turb_p,turb_q,turb_r,density,speed_of_sound,probe_x,probe_y,probe_z,phi,theta,psi,p,q,r,"
            "airspeed,alpha,beta,throttle,el,ail,rdr,el_cmd,ail_cmd,rdr_cmd,xi_n,xi_e,xi_up\n";
    ctx.log().info("receiver {}: recording {}", id_, path.string());
  }
}

void ReceiverNode::publish(const Eigen::Vector3d& origin_ned) {
  const ReceiverOutputs o = model_->outputs();
  msg::ReceiverState m;
  m.receiver_id(id_);
  m.drogue_id(drogue_id_);
  m.position_ned(to_msg(o.cg_ned));
  m.velocity_ned(to_msg(o.vel_ned));
  m.euler(to_msg(o.euler));
  m.body_rates(to_msg(o.pqr));
  m.airspeed(o.airspeed);
  m.alpha(o.alpha);
  m.beta(o.beta);
  m.probe_ned(to_msg(o.probe_ned));
  m.probe_velocity_ned(to_msg(o.probe_vel_ned));
  m.forebody_ned(to_msg(o.forebody_ned));
  m.probe_d(to_msg(o.probe_ned - origin_ned));
  m.throttle(o.throttle);
  m.surfaces(to_msg(o.surfaces));
  out_->write(m);
}

void ReceiverNode::publish_lost() {
  msg::ReceiverState m;
  m.receiver_id(id_);
  m.drogue_id(drogue_id_);
  set_receiver_lost(m);
  out_->write(m);
}

void ReceiverNode::lose(NodeContext& ctx, const StepInfo& s, const std::string& what) {
  lost_ = true;
  lost_t_ = s.t;
  ctx.log().warn("receiver {}: LOST at t = {:.3f} s (step {}): {}; from now on it publishes a ReceiverState "
                 "whose float fields are NaN (idl/PROTOCOL.md, 'Receiver lost / departure'): the guidance "
                 "reports a departure, the run goes on",
                 id_, s.t, s.k, what);
  if (csv_.is_open()) {
    csv_.close();
    ctx.log().info("receiver {}: receiver-{}.csv ends at the last finite step (before t = {:.3f} s)", id_, id_, s.t);
  }
}

void ReceiverNode::initialize(NodeContext& /*ctx*/) { publish(nominal_origin_); }

void ReceiverNode::step(NodeContext& ctx, const StepInfo& s) {
  if (lost_) {
    // Lost for good: no inputs are read (the atmosphere sends no wind for a lost
    // receiver), the model is not stepped.
    publish_lost();
    return;
  }
  const msg::WindSample& w = wind_in_->at(wind_key(msg::BODY_RECEIVER, id_), s.k);
  if (w.points().empty())
    throw InputError("receiver " + std::to_string(id_) + ": WindSample(BODY_RECEIVER) stamped " +
                     std::to_string(s.k) + " has no point");
  const msg::WindPoint& p = w.points()[0];
  ReceiverInputs in;
  in.wind_ned = from_msg(p.wind_ned());
  in.turb_pqr = from_msg(p.turb_rates());
  in.density = p.density();
  in.speed_of_sound = p.speed_of_sound();
  if (!in.wind_ned.allFinite() || !in.turb_pqr.allFinite() || !(in.density > 0.01 && in.density < 2.0) ||
      !(in.speed_of_sound > 200.0 && in.speed_of_sound < 400.0))
    throw InputError("receiver " + std::to_string(id_) + ": WindSample(BODY_RECEIVER) stamped " +
                     std::to_string(s.k) + " is not finite or out of range (density " +
                     std::to_string(in.density) + " kg/m^3, speed of sound " +
                     std::to_string(in.speed_of_sound) + " m/s)");
  const msg::DrogueState& d = drogue_in_->at(drogue_id_, s.k);
  const Eigen::Vector3d origin = from_msg(d.origin_ned());
  if (!origin.allFinite())
    throw InputError("receiver " + std::to_string(id_) + ": DrogueState " + std::to_string(drogue_id_) +
                     " stamped " + std::to_string(s.k) + " has a non-finite origin_ned");
  const msg::GuidanceCommand& g = cmd_in_->at(id_, s.k);
  const Eigen::Vector3d ref = from_msg(g.probe_reference_d()), vel = from_msg(g.probe_velocity_reference_d());
  if (ref.allFinite() && vel.allFinite() && ref.norm() <= ref_limit_ && vel.norm() <= vel_limit_) {
    if (refusing_)
      ctx.log().info("receiver {}: step {}: valid reference again after {} refused", id_, s.k, refused_);
    refusing_ = false;
    ref_d_ = ref;
    ref_vel_d_ = vel;
  } else {
    ++refused_;
    if (!refusing_ || refused_ % 100 == 0)
      ctx.log().warn("receiver {}: step {}: GuidanceCommand refused: reference [{}, {}, {}] m, velocity "
                     "[{}, {}, {}] m/s (limits {} m, {} m/s, finite); keeping the last valid reference "
                     "[{:.3f}, {:.3f}, {:.3f}] m ({} refused so far)",
                     id_, s.k, ref.x(), ref.y(), ref.z(), vel.x(), vel.y(), vel.z(), ref_limit_, vel_limit_,
                     ref_d_.x(), ref_d_.y(), ref_d_.z(), refused_);
    refusing_ = true;
  }
  const Eigen::Vector3d v_origin(speed_, 0.0, 0.0);
  in.target_ned = origin + ref_d_;
  in.target_vel_ned = v_origin + ref_vel_d_;
  try {
    model_->step(in, s.dt);
  } catch (const std::exception& e) {
    // The integrator failed (CVODE error): the aircraft left what the model can
    // integrate. That is an outcome of the run, not a failure of the simulation.
    lose(ctx, s, std::string("the model failed to integrate step ") + std::to_string(s.k) + ": " + e.what());
    publish_lost();
    return;
  }
  {
    const ReceiverOutputs o = model_->outputs();
    if (!o.cg_ned.allFinite() || !o.vel_ned.allFinite() || !o.euler.allFinite() || !o.pqr.allFinite() ||
        !std::isfinite(o.airspeed) || !std::isfinite(o.alpha) || !std::isfinite(o.beta) ||
        !o.probe_ned.allFinite() || !o.probe_vel_ned.allFinite() || !o.forebody_ned.allFinite() ||
        !std::isfinite(o.throttle) || !o.surfaces.allFinite()) {
      lose(ctx, s, "the state after step " + std::to_string(s.k) + " is not finite (divergence)");
      publish_lost();
      return;
    }
  }
  publish(origin + v_origin * s.dt);
  if (csv_.is_open()) {
    const ReceiverOutputs o = model_->outputs();
    const Eigen::Vector3d pd = o.probe_ned - (origin + v_origin * s.dt);
    Controls c{};
    Eigen::Vector3d xi = Eigen::Vector3d::Zero();
    if (const auto* f = dynamic_cast<const F16Receiver*>(model_.get())) {
      c = f->last_command();
      xi = f->autopilot().integrals();
    }
    fmt::memory_buffer b;
    auto v3 = [&](const Eigen::Vector3d& v) { fmt::format_to(std::back_inserter(b), ",{},{},{}", v.x(), v.y(), v.z()); };
    fmt::format_to(std::back_inserter(b), "{}", s.t);
    v3(ref_d_);
    v3(ref_vel_d_);
    v3(origin);
    v3(in.wind_ned);
    v3(in.turb_pqr);
    fmt::format_to(std::back_inserter(b), ",{},{}", in.density, in.speed_of_sound);
    v3(pd);
    v3(o.euler);
    v3(o.pqr);
    fmt::format_to(std::back_inserter(b), ",{},{},{},{}", o.airspeed, o.alpha, o.beta, o.throttle);
    v3(o.surfaces);
    fmt::format_to(std::back_inserter(b), ",{},{},{}", c.el, c.ail, c.rdr);
    v3(xi);
    b.push_back('\n');
    csv_.write(b.data(), static_cast<std::streamsize>(b.size()));
  }
}

void ReceiverNode::finish(NodeContext& ctx, bool completed) {
  if (csv_.is_open()) csv_.close();
  ctx.log().info("receiver {}: {} run; {} guidance references refused{}", id_,
                 completed ? "completed" : "aborted", refused_,
                 lost_ ? fmt::format("; lost at t = {:.3f} s", lost_t_) : std::string());
}

}  // namespace aar::receiver
