#include "docking_cycle.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace aar::guidance {

namespace {

constexpr double kTimeEps = 1e-9;

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

void need(bool ok, const std::string& where, const std::string& what) {
  if (!ok) throw std::invalid_argument(where + "." + what);
}

}  // namespace

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::Standby: return "standby";
    case Phase::Observe: return "observe";
    case Phase::Approach: return "approach";
    case Phase::Retreat: return "retreat";
    case Phase::Hold: return "hold";
    case Phase::Done: return "done";
  }
  return "?";
}

void validate(const CycleParams& p, const std::string& w) {
  need(p.attempts >= 1, w, "attempts must be >= 1");
  need(p.standby_m > 0, w, "standby_m must be > 0");
  need(p.observe_s >= 0, w, "observe_s must be >= 0");
  need(p.closing_speed_mps > 0, w, "closing_speed_mps must be > 0 (paper: 0.5-1 m/s)");
  need(p.rc_m > 0, w, "rc_m must be > 0");
  need(p.abort_error_m > p.rc_m, w, "abort_error_m must be larger than rc_m");
  need(p.start_s >= 0 && p.cycle_s >= 0, w, "start_s and cycle_s must be >= 0");
  need(p.transit_speed_mps > 0 && p.retreat_speed_mps > 0, w,
       "transit_speed_mps and retreat_speed_mps must be > 0");
  need(p.max_lateral_speed_mps > 0, w, "max_lateral_speed_mps must be > 0");
  need(p.overrun_m > 0, w, "overrun_m must be > 0 (the ramp must pass the drogue plane)");
  need(p.contact_hold_s >= 0, w, "contact_hold_s must be >= 0");
  need(p.sensor_timeout_s > 0, w, "sensor_timeout_s must be > 0");
  need(p.nogo_ratio > 0, w, "nogo_ratio must be > 0");
  need(p.min_observe_samples >= 1, w, "min_observe_samples must be >= 1");
  need(p.standby_tolerance_m > 0 && p.settle_timeout_s >= 0, w,
       "standby_tolerance_m must be > 0 and settle_timeout_s >= 0");
  need(p.start_reference_d.allFinite(), w, "start reference must be finite");
}

void DockingCycle::Welford::add(const Eigen::Vector3d& x) {
  ++n;
  const Eigen::Vector3d d = x - mean;
  mean += d / n;
  m2 += d.cwiseProduct(x - mean);
}

Eigen::Vector3d DockingCycle::Welford::var() const {
  return n > 1 ? Eigen::Vector3d(m2 / (n - 1)) : Eigen::Vector3d::Zero();
}

DockingCycle::DockingCycle(const CycleParams& p, const IlcLaw& law, const std::string& where)
    : p_(p), law_(law), tracker_(p.tracker, where) {
  validate(p, where);
  cmd_.reference_d = p.start_reference_d;
  cmd_.velocity_d.setZero();
  cmd_.phase = Phase::Standby;
  cmd_.attempt = 1;
}

Eigen::Vector3d DockingCycle::standby_point() const {
  const auto a = law_.aim(std::numeric_limits<double>::infinity(), p_eq_, p_eq_);
  return {p_eq_.x() - p_.standby_m, a.point.y(), a.point.z()};
}

bool DockingCycle::move_toward(const Eigen::Vector3d& target, double speed, double dt) {
  const Eigen::Vector3d delta = target - cmd_.reference_d;
  const double d = delta.norm();
  const double s = speed * dt;
  if (d <= s) {
    cmd_.reference_d = target;
    cmd_.velocity_d.setZero();
    return true;
  }
  cmd_.reference_d += delta * (s / d);
  cmd_.velocity_d = delta * (speed / d);
  return false;
}

void DockingCycle::enter(Phase ph, double t, const std::string& why) {
  phase_ = ph;
  phase_t0_ = t;
  std::string line = fmt("t = %.2f s: attempt %.0f: ", t, cmd_.attempt) + phase_name(ph);
  if (!why.empty()) line += " (" + why + ")";
  notes_.push_back(line);
}

void DockingCycle::finish_attempt(AttemptResult r, double t) {
  r.attempt = cmd_.attempt;
  r.strategy = law_.params().strategy;
  r.r_bow_d = law_.r_bow();
  r.r_off_d = law_.r_off();
  results_.push_back(r);
  event_ = r;
  cmd_.velocity_d.setZero();
  // The attempt is over: never let the reference lead the probe past the drogue plane.
  if (last_usable_) cmd_.reference_d.x() = std::min(cmd_.reference_d.x(), last_probe_.x());
  hold_until_ = r.success ? t + p_.contact_hold_s : t;
  enter(Phase::Retreat, t,
        fmt("T = %.3f s, dR = %.3f m, ", r.terminal_time, r.radial_error) +
            (r.aborted ? "ABORTED" : (r.success ? "success" : "fail")) +
            (r.learned ? ", learned" : ", not learned") + (r.note.empty() ? "" : ": " + r.note));
}

void DockingCycle::evaluate_observation(double t_next) {
  Observation o;
  o.samples = obs_drogue_.n;
  o.drogue_mean = obs_drogue_.mean;
  const Eigen::Vector3d vd = obs_drogue_.var(), vp = obs_probe_.var();
  o.sigma_dr = std::sqrt(vd.y() + vd.z());
  o.sigma_pr = std::sqrt(vp.y() + vp.z());
  o.fluctuation = law_.params().strategy == 2 ? o.sigma_pr : std::hypot(o.sigma_dr, o.sigma_pr);
  const double limit = p_.nogo_ratio * p_.rc_m;
  if (o.samples < p_.min_observe_samples) {
    o.go = false;
    o.reason = fmt("no-go: only %.0f measurements in %.1f s of observation (need %.0f)",
                   o.samples, p_.observe_s, p_.min_observe_samples);
  } else if (!(o.fluctuation <= limit)) {
    o.go = false;
    o.reason = fmt("no-go: fluctuation %.3f m (drogue %.3f m, probe %.3f m) > %.3f m allowed",
                   o.fluctuation, o.sigma_dr, o.sigma_pr, limit) +
               " (nogo_ratio x R_C)";
  } else {
    o.go = true;
    o.reason = fmt("go: fluctuation %.3f m <= %.3f m, equilibrium y %.3f z %.3f m", o.fluctuation,
                   limit, o.drogue_mean.y(), o.drogue_mean.z());
  }
  obs_ = o;
  obs_drogue_ = Welford{};
  obs_probe_ = Welford{};
  if (o.go) {
    p_eq_ = o.drogue_mean;
    x_start_ = cmd_.reference_d.x();
    have_prev_ = false;
    last_fresh_t_ = t_next;
    ramp_end_t_ = -1.0;
    enter(Phase::Approach, t_next, o.reason);
  } else {
    enter(Phase::Hold, t_next, o.reason);
  }
}

void DockingCycle::approach_step(double t, double dt, const MeasurementIn& m, bool usable) {
  const double t_next = t + dt;
  auto abort = [&](double t_abort, const Eigen::Vector3d& rel, const std::string& why) {
    AttemptResult r;
    r.terminal_time = t_abort;
    r.terminal_error_d = rel;
    r.radial_error = std::hypot(rel.y(), rel.z());
    r.success = false;
    r.aborted = true;
    r.learned = false;
    r.note = why;
    finish_attempt(r, t_next);
  };

  if (usable && m.fresh) {
    const Eigen::Vector3d rel = m.relative_d;
    const double tm = m.measured_time;
    last_fresh_t_ = t;
    if (!have_prev_ && rel.x() <= 0.0) {
      abort(tm, rel, "probe at or past the drogue plane when the approach started");
      return;
    }
    if (have_prev_ && prev_rel_.x() > 0.0 && rel.x() <= 0.0) {
      // Eq. 2: first crossing of Delta x = 0, linear between the two images.
      const double w = prev_rel_.x() / (prev_rel_.x() - rel.x());
      AttemptResult r;
      r.terminal_time = prev_t_ + w * (tm - prev_t_);
      r.terminal_error_d = prev_rel_ + w * (rel - prev_rel_);
      r.terminal_error_d.x() = 0.0;
      r.radial_error = std::hypot(r.terminal_error_d.y(), r.terminal_error_d.z());  // Eq. 5
      r.success = r.radial_error < p_.rc_m;                                       // Eq. 6
      r.aborted = false;
      if (r.terminal_error_d.norm() <= p_.abort_error_m) {
        law_.learn(r.terminal_error_d);  // Eq. 8 / Eq. 14
        r.learned = true;
      } else {
        r.learned = false;
        r.note = fmt("terminal error %.3f m past the safety limit %.3f m: not learned",
                     r.terminal_error_d.norm(), p_.abort_error_m);
      }
      finish_attempt(r, t_next);
      return;
    }
    const double radial = std::hypot(rel.y(), rel.z());
    if (radial > p_.abort_error_m) {
      abort(tm, rel, fmt("safety abort: radial error %.3f m > %.3f m at Delta x = %.3f m", radial,
                         p_.abort_error_m, rel.x()));
      return;
    }
    have_prev_ = true;
    prev_t_ = tm;
    prev_rel_ = rel;
  }
  if (t - last_fresh_t_ > p_.sensor_timeout_s + kTimeEps) {
    abort(t, last_rel_, fmt("safety abort: no valid measurement for %.3f s (limit %.3f s)",
                            t - last_fresh_t_, p_.sensor_timeout_s));
    return;
  }

  // x: the approach ramp (closing speed as feed-forward) until past the drogue plane.
  const double x_end = p_eq_.x() + p_.overrun_m;
  double x = x_start_ + p_.closing_speed_mps * (t_next - phase_t0_);
  double vx = p_.closing_speed_mps;
  if (x >= x_end) {
    x = x_end;
    vx = 0.0;
    if (ramp_end_t_ < 0.0) ramp_end_t_ = t_next;
    if (t_next - ramp_end_t_ > 5.0) {
      abort(t, last_rel_, "safety abort: no crossing of the drogue plane (Eq. 2) 5 s after the ramp ended");
      return;
    }
  }
  // y, z: the law's aim (Eqs. 7, 13, 16), rate-limited.
  const double dx = last_usable_ ? last_rel_.x() : std::numeric_limits<double>::infinity();
  const bool tracked = p_.drogue_tracker && tracker_.started();
  const Eigen::Vector3d live = tracked ? tracker_.position(t_next) : (last_usable_ ? last_drogue_ : p_eq_);
  const IlcLaw::Aim aim = law_.aim(dx, p_eq_, live);
  Eigen::Vector2d d(aim.point.y() - cmd_.reference_d.y(), aim.point.z() - cmd_.reference_d.z());
  const double dmax = p_.max_lateral_speed_mps * dt;
  Eigen::Vector2d v = d / dt;
  if (d.norm() > dmax) {
    d *= dmax / d.norm();
    v = d / dt;
  } else if (tracked && aim.tracking) {
    // On the aim: the reference moves with the tracked drogue.
    v = Eigen::Vector2d(tracker_.velocity().y(), tracker_.velocity().z());
    if (v.norm() > p_.max_lateral_speed_mps) v *= p_.max_lateral_speed_mps / v.norm();
  }
  cmd_.reference_d = Eigen::Vector3d(x, cmd_.reference_d.y() + d.x(), cmd_.reference_d.z() + d.y());
  cmd_.velocity_d = Eigen::Vector3d(vx, v.x(), v.y());
}

const Command& DockingCycle::step(double t, double dt, const MeasurementIn& m) {
  if (!(dt > 0.0)) throw std::invalid_argument("DockingCycle::step: dt must be > 0");
  event_.reset();
  notes_.clear();
  const bool finite = m.relative_d.allFinite() && m.probe_d.allFinite() &&
                      m.drogue_d.allFinite() && std::isfinite(m.measured_time);
  if (m.valid && !finite) {
    ++rejected_;
    if (rejected_ == 1 || rejected_ % 1000 == 0)
      notes_.push_back(fmt("t = %.2f s: measurement flagged valid but not finite: treated as a "
                           "dropout (%.0f so far)", t, static_cast<double>(rejected_)));
  }
  const bool usable = m.valid && finite;
  if (usable && m.fresh) tracker_.update(m.measured_time, m.drogue_d);
  if (usable) {
    last_usable_ = true;
    last_rel_ = m.relative_d;
    last_drogue_ = m.drogue_d;
    last_probe_ = m.probe_d;
  }
  const double t_next = t + dt;

  switch (phase_) {
    case Phase::Standby: {
      const bool reached = move_toward(standby_point(), p_.transit_speed_mps, dt);
      const double slot = p_.start_s + (cmd_.attempt - 1) * p_.cycle_s;
      if (reached && t_next >= slot - kTimeEps) {
        const double waiting = t_next - std::max(slot, phase_t0_);
        const bool settled =
            !usable || (m.probe_d - cmd_.reference_d).norm() <= p_.standby_tolerance_m;
        if (settled || waiting >= p_.settle_timeout_s) {
          obs_drogue_ = Welford{};
          obs_probe_ = Welford{};
          enter(Phase::Observe, t_next,
                settled ? "" : "probe not settled at standby after settle_timeout_s");
        }
      }
      break;
    }
    case Phase::Observe:
    case Phase::Hold:
      cmd_.velocity_d.setZero();
      if (usable && m.fresh) {
        obs_drogue_.add(m.drogue_d);
        obs_probe_.add(m.probe_d);
      }
      if (t_next - phase_t0_ >= p_.observe_s - kTimeEps) evaluate_observation(t_next);
      break;
    case Phase::Approach:
      approach_step(t, dt, m, usable);
      break;
    case Phase::Retreat:
      if (t_next <= hold_until_ + kTimeEps) {
        cmd_.velocity_d.setZero();  // contact: hold the probe in the coupling
      } else if (move_toward(standby_point(), p_.retreat_speed_mps, dt)) {
        if (static_cast<int>(cmd_.attempt) >= p_.attempts) {
          enter(Phase::Done, t_next, "all attempts made");
        } else {
          ++cmd_.attempt;
          enter(Phase::Standby, t_next, "");
        }
      }
      break;
    case Phase::Done:
      move_toward(standby_point(), p_.transit_speed_mps, dt);
      break;
  }
  cmd_.phase = phase_;
  return cmd_;
}

}  // namespace aar::guidance
