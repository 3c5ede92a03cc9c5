#include "node.h"

#include "aar/convert.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>
#include <string>

#include "aar/physics/isa.h"
#include "aar/receiver_lost.h"
#include "offset_store.h"

namespace aar::guidance {

namespace {

nlohmann::json jvec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

GuidanceNode::~GuidanceNode() {
  if (events_) std::fclose(events_);
  if (history_) std::fclose(history_);
}

void GuidanceNode::declare(NodeContext& ctx) {
  const uint16_t id = ctx.self().vehicle_id;
  in_ = &ctx.input<msg::RelativeMeasurement>();
  in_->expect(id);
  state_in_ = &ctx.input<msg::ReceiverState>();
  state_in_->expect(id);
  cmd_out_ = &ctx.output<msg::GuidanceCommand>();
  cmd_out_->produces(id);
  event_out_ = &ctx.output<msg::DockingEvent>();
  event_out_->produces(id);
}

void GuidanceNode::configure(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  auto& log = ctx.log();
  receiver_id_ = ctx.self().vehicle_id;
  const size_t i = sc.receiver_index(receiver_id_);
  const std::string r = "receivers[" + std::to_string(i) + "].";
  const std::string g = r + "guidance";
  const std::string k = g + ".";
  drogue_id_ = static_cast<uint16_t>(sc.get<int>(r + "drogue"));
  const size_t j = sc.drogue_index(drogue_id_);
  const std::string d = "tanker.drogues[" + std::to_string(j) + "].";
  run_name_ = sc.name();

  IlcParams ip;
  ip.strategy = sc.get<int>(k + "strategy");
  ip.kp = scenario_vec3(sc, k + "kp");
  ip.xa_m = sc.get<double>(k + "xa_m");

  CycleParams cp;
  cp.attempts = sc.get<int>(k + "attempts");
  cp.standby_m = sc.get<double>(k + "standby_m");
  cp.observe_s = sc.get<double>(k + "observe_s");
  cp.closing_speed_mps = sc.get<double>(k + "closing_speed_mps");
  cp.rc_m = sc.get<double>(k + "rc_m");
  cp.abort_error_m = sc.get<double>(k + "abort_error_m");
  cp.start_s = sc.get<double>(k + "start_s");
  cp.cycle_s = sc.get<double>(k + "cycle_s");
  cp.transit_speed_mps = sc.get<double>(k + "transit_speed_mps");
  cp.retreat_speed_mps = sc.get<double>(k + "retreat_speed_mps");
  cp.max_lateral_speed_mps = sc.get<double>(k + "max_lateral_speed_mps");
  cp.overrun_m = sc.get<double>(k + "overrun_m");
  cp.sensor_timeout_s = sc.get<double>(k + "sensor_timeout_s");
  cp.nogo_ratio = sc.get<double>(k + "nogo_ratio");
  cp.min_observe_samples = sc.get<int>(k + "min_observe_samples");
  cp.standby_tolerance_m = sc.get<double>(k + "standby_tolerance_m");
  cp.settle_timeout_s = sc.get<double>(k + "settle_timeout_s");
  cp.start_reference_d = scenario_vec3(sc, r + "start_d_m");
  cp.drogue_tracker = sc.get<bool>(k + "drogue_tracker");
  cp.tracker.sigma_a = sc.get<double>(k + "tracker_sigma_a_mps2");
  cp.tracker.sigma_m = sc.get<double>(k + "tracker_sigma_m");
  cp.tracker.period_s = 1.0 / sc.get<double>(r + "sensor.rate_hz");
  cp.tracker.gap_s = std::max(cp.sensor_timeout_s, 2.0 * cp.tracker.period_s);

  // Flight condition and the pendulum estimator (Eqs. 17-22).
  altitude_m_ = sc.get<double>("tanker.altitude_m");
  condition_.speed_mps = sc.get<double>("tanker.speed_mps");
  condition_.density_kgpm3 = physics::isa(altitude_m_).density;
  EstimatorParams ep;
  ep.pendulum.drogue_mass_kg = sc.get<double>(d + "drogue_mass_kg");
  ep.pendulum.hose_line_density_kgpm = sc.get<double>(d + "hose_line_density_kgpm");
  ep.pendulum.hose_length_m = sc.get<double>(d + "hose_length_m");
  ep.pendulum.theta0_rad = sc.get<double>(k + "pendulum_theta0_deg") * M_PI / 180.0;
  ep.pendulum.ref_speed_mps = sc.get<double>(k + "bow_force_ref_speed_mps");
  ep.pendulum.ref_density_kgpm3 = sc.get<double>(k + "bow_force_ref_density_kgpm3");
  ep.bow_force_ref_n = scenario_vec3(sc, k + "bow_force_n");

  const std::string sp = sc.get<std::string>(k + "store_path");
  store_path_ = sp.empty() ? ctx.run_dir() / "learned_offsets.json" : std::filesystem::path(sp);
  store_save_ = sc.get<bool>(k + "store_save");

  Eigen::Vector3d r_bow0 = Eigen::Vector3d::Zero(), r_off0 = Eigen::Vector3d::Zero();
  std::string source = "zero";
  if (sc.get<bool>(k + "store_load")) {
    std::optional<StoredOffsets> st;
    try {
      st = load_offsets(store_path_, receiver_id_);
    } catch (const std::exception& e) {
      throw ScenarioError(sc.origin() + ": " + k + "store_load: " + e.what());
    }
    if (st) {
      const Condition a{st->speed_mps, st->density_kgpm3};
      r_bow0 = transfer_bow_offset(ep, st->r_bow, a, condition_);
      r_off0 = transfer_tracking_offset(st->r_off, a, condition_);
      source = "store " + store_path_.string() + " (receiver " + std::to_string(st->receiver_id) +
               ", learned at " + std::to_string(st->speed_mps) + " m/s, rho " +
               std::to_string(st->density_kgpm3) + " kg/m^3; scaled by Eq. 22)";
    } else {
      log.warn("{}store_load is set but {} holds no learned offsets: starting from {}", k,
               store_path_.string(), sc.get<bool>(k + "initial_value") ? "the estimator" : "zero");
    }
  }
  if (source == "zero" && sc.get<bool>(k + "initial_value")) {
    r_bow0 = initial_bow_offset(ep, condition_);
    source = "pendulum initial value estimator (Eqs. 20-22)";
    if (ip.strategy == 2)
      log.warn("{}initial_value sets r_bow (Eq. 21), which Strategy 2 does not use; r_off starts at zero",
               k);
  }

  // Flight envelope (model/envelope.h). The angle-of-attack limits default to the range
  // of the aerodynamic tables the receiver flies with (its data file); the reduced model
  // has no aerodynamics (it reports alpha 0) and gets no limit unless the keys are set.
  const std::string ek = r + "envelope.";
  envelope_where_ = r + "envelope";
  envelope_.max_distance_m = sc.get<double>(ek + "max_distance_m");
  envelope_.max_bank_deg = sc.get<double>(ek + "max_bank_deg");
  std::string alpha_source = "scenario";
  const bool has_min = sc.has(ek + "alpha_min_deg"), has_max = sc.has(ek + "alpha_max_deg");
  envelope_.check_alpha = has_min || has_max || sc.get<std::string>(r + "model") == "f16";
  if (envelope_.check_alpha && !(has_min && has_max)) {
    std::string df = sc.get<std::string>(r + "data_file");
    if (df.empty()) df = AAR_F16_DATA_FILE;
    try {
      const auto range = table_alpha_range_deg(df);
      envelope_.alpha_min_deg = range.first;
      envelope_.alpha_max_deg = range.second;
    } catch (const std::exception& e) {
      throw ScenarioError(sc.origin() + ": " + ek + "alpha_min_deg / alpha_max_deg absent and " + e.what() +
                          "; set both keys or fix " + r + "data_file");
    }
    alpha_source = "the aerodynamic tables' range in " + df;
  }
  if (has_min) envelope_.alpha_min_deg = sc.get<double>(ek + "alpha_min_deg");
  if (has_max) envelope_.alpha_max_deg = sc.get<double>(ek + "alpha_max_deg");

  try {
    validate(envelope_, envelope_where_);
    IlcLaw law(ip, r_bow0, r_off0, g);
    validate(cp, g);
    cycle_ = std::make_unique<DockingCycle>(cp, law, g);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(sc.origin() + ": " + e.what());
  }
  log.info("guidance for receiver {} (drogue {}): strategy {}, K_p [{}, {}, {}], {} attempts, "
           "R_C {} m, standby {} m, observe {} s, closing {} m/s, slots {} s + k x {} s",
           receiver_id_, drogue_id_, ip.strategy, ip.kp.x(), ip.kp.y(), ip.kp.z(), cp.attempts,
           cp.rc_m, cp.standby_m, cp.observe_s, cp.closing_speed_mps, cp.start_s, cp.cycle_s);
  log.info("initial learning terms from {}: r_bow [{:.4f}, {:.4f}, {:.4f}] m, r_off [{:.4f}, "
           "{:.4f}, {:.4f}] m; condition {} m/s, rho {:.4f} kg/m^3",
           source, r_bow0.x(), r_bow0.y(), r_bow0.z(), r_off0.x(), r_off0.y(), r_off0.z(),
           condition_.speed_mps, condition_.density_kgpm3);

  if (envelope_.check_alpha)
    log.info("envelope of receiver {}: probe within {} m of the drogue, |bank| <= {} deg, alpha in [{}, {}] "
             "deg (alpha limits from {}), state finite",
             receiver_id_, envelope_.max_distance_m, envelope_.max_bank_deg, envelope_.alpha_min_deg,
             envelope_.alpha_max_deg, alpha_source);
  else
    log.info("envelope of receiver {}: probe within {} m of the drogue, |bank| <= {} deg, state finite "
             "(no angle-of-attack limit: reduced model)",
             receiver_id_, envelope_.max_distance_m, envelope_.max_bank_deg);
}

void GuidanceNode::write_command(const Command& c) {
  msg::GuidanceCommand m;
  m.receiver_id(receiver_id_);
  m.probe_reference_d(to_msg(c.reference_d));
  m.probe_velocity_reference_d(to_msg(c.velocity_d));
  m.phase(static_cast<msg::GuidancePhase>(static_cast<int>(c.phase)));
  m.attempt(c.attempt);
  cmd_out_->write(m);
}

void GuidanceNode::initialize(NodeContext& ctx) {
  const auto id = std::to_string(receiver_id_);
  const auto ev = ctx.run_dir() / ("events-" + id + ".jsonl");
  const auto hi = ctx.run_dir() / ("history-" + id + ".csv");
  events_ = std::fopen(ev.c_str(), "w");
  history_ = std::fopen(hi.c_str(), "w");
  if (!events_ || !history_)
    throw std::runtime_error("guidance: cannot write " + ev.string() + " / " + hi.string());
  std::fprintf(history_, "t,phase,attempt,ref_x,ref_y,ref_z,rel_x,rel_y,rel_z,valid\n");
  in_force_ = cycle_->command();
  write_command(in_force_);
}

void GuidanceNode::step(NodeContext& ctx, const StepInfo& s) {
  const msg::RelativeMeasurement& rm = in_->at(receiver_id_, s.k);
  MeasurementIn m;
  m.valid = rm.valid();
  m.fresh = rm.fresh();
  m.measured_time = rm.measured_time();
  m.relative_d = from_msg(rm.relative_d());
  m.probe_d = from_msg(rm.probe_d());
  m.drogue_d = from_msg(rm.drogue_d());
  std::fprintf(history_, "%.6f,%s,%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d\n", s.t,
               phase_name(in_force_.phase), in_force_.attempt, in_force_.reference_d.x(),
               in_force_.reference_d.y(), in_force_.reference_d.z(), m.relative_d.x(),
               m.relative_d.y(), m.relative_d.z(), m.valid ? 1 : 0);

  if (!departed_) {
    const msg::ReceiverState& rs = state_in_->at(receiver_id_, s.k);
    EnvelopeSample es;
    es.state_finite = receiver_state_finite(rs);
    es.probe_d = from_msg(rs.probe_d());
    es.bank_rad = rs.euler().x();
    es.alpha_rad = rs.alpha();
    es.measurement_valid = m.valid;
    es.relative_d = m.relative_d;
    if (auto why = envelope_violation(envelope_, es, envelope_where_)) depart(ctx, s, *why);
  }
  if (departed_) {
    // Stop attempting: hold the reference in force, phase DONE, no feed-forward.
    in_force_.phase = Phase::Done;
    in_force_.velocity_d.setZero();
    write_command(in_force_);
    return;
  }

  const Command& c = cycle_->step(s.t, s.dt, m);
  for (const auto& line : cycle_->notes()) ctx.log().info("{}", line);
  write_command(c);
  in_force_ = c;

  if (const auto& e = cycle_->event()) {
    msg::DockingEvent de;
    de.receiver_id(receiver_id_);
    de.attempt(e->attempt);
    de.strategy(static_cast<uint16_t>(e->strategy));
    de.terminal_time(e->terminal_time);
    de.terminal_error_d(to_msg(e->terminal_error_d));
    de.radial_error(e->radial_error);
    de.success(e->success);
    de.aborted(e->aborted);
    de.learned(e->learned);
    de.r_bow_d(to_msg(e->r_bow_d));
    de.r_off_d(to_msg(e->r_off_d));
    de.note(e->note.substr(0, 127));
    event_out_->write(de);
    const nlohmann::json j = {{"index", e->attempt},
                              {"terminal_time_s", e->terminal_time},
                              {"terminal_error_m", jvec(e->terminal_error_d)},
                              {"radial_error_m", e->radial_error},
                              {"success", e->success},
                              {"aborted", e->aborted},
                              {"learned", e->learned},
                              {"strategy", e->strategy},
                              {"r_bow", jvec(e->r_bow_d)},
                              {"r_off", jvec(e->r_off_d)},
                              {"note", e->note}};
    std::fprintf(events_, "%s\n", j.dump().c_str());
    std::fflush(events_);
  }
}

void GuidanceNode::depart(NodeContext& ctx, const StepInfo& s, const std::string& why) {
  departed_ = true;
  departed_t_ = s.t;
  departed_why_ = why;
  const size_t done = cycle_->results().size();
  ctx.log().warn("receiver {} DEPARTED at t = {:.3f} s: {}; the guidance stops attempting ({} attempt(s) "
                 "completed, attempt {} was in phase {})",
                 receiver_id_, s.t, why, done, in_force_.attempt, phase_name(in_force_.phase));
  const nlohmann::json j = {{"type", "departure"}, {"t_s", s.t}, {"reason", why},
                            {"attempts_completed", done}, {"attempt", in_force_.attempt},
                            {"phase", phase_name(in_force_.phase)}};
  std::fprintf(events_, "%s\n", j.dump().c_str());
  std::fflush(events_);
}

void GuidanceNode::finish(NodeContext& ctx, bool completed) {
  if (history_) {
    std::fclose(history_);
    history_ = nullptr;
  }
  if (events_) {
    std::fclose(events_);
    events_ = nullptr;
  }
  if (!cycle_) return;
  int learned = 0, success = 0;
  for (const auto& e : cycle_->results()) {
    learned += e.learned ? 1 : 0;
    success += e.success ? 1 : 0;
  }
  ctx.log().info("guidance for receiver {}: {} attempts, {} successful, {} learned from{}; "
                 "r_bow [{:.4f}, {:.4f}, {:.4f}] m, r_off [{:.4f}, {:.4f}, {:.4f}] m; "
                 "{} measurements flagged valid but not finite were ignored{}",
                 receiver_id_, cycle_->results().size(), success, learned,
                 completed ? "" : " (run aborted)", cycle_->law().r_bow().x(),
                 cycle_->law().r_bow().y(), cycle_->law().r_bow().z(), cycle_->law().r_off().x(),
                 cycle_->law().r_off().y(), cycle_->law().r_off().z(), cycle_->rejected_samples(),
                 departed_ ? fmt::format("; DEPARTED at t = {:.3f} s: {}", departed_t_, departed_why_)
                           : std::string());
  if (store_save_ && learned > 0) {
    StoredOffsets st;
    st.receiver_id = receiver_id_;
    st.drogue_id = drogue_id_;
    st.strategy = cycle_->law().params().strategy;
    st.speed_mps = condition_.speed_mps;
    st.density_kgpm3 = condition_.density_kgpm3;
    st.altitude_m = altitude_m_;
    st.r_bow = cycle_->law().r_bow();
    st.r_off = cycle_->law().r_off();
    st.learned_attempts = learned;
    st.run = run_name_;
    try {
      save_offsets(store_path_, st);
      ctx.log().info("learned offsets saved to {}", store_path_.string());
    } catch (const std::exception& e) {
      ctx.log().error("could not save the learned offsets: {}", e.what());
    }
  }
}

}  // namespace aar::guidance
