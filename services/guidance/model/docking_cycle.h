#pragma once
// The docking cycle of the paper's section 4.2 around an ILC law (ilc.h). DDS-free.
//
// Per attempt k = 1 .. attempts:
//  1. STANDBY: move the reference to the standby point, standby_m behind the drogue
//     equilibrium (x) and on the aim line of the law (y, z), at transit_speed_mps; wait
//     there until the attempt's slot, start_s + (k - 1) cycle_s (paper Fig. 8: one
//     attempt every 50 s), and until the probe is within standby_tolerance_m of the
//     reference (or settle_timeout_s has passed).
//  2. OBSERVE for observe_s: from the fresh valid measurements estimate the drogue
//     equilibrium p_eq (mean of drogue_d), its fluctuation sigma_dr = sqrt(var y + var z)
//     and the probe's station-keeping fluctuation sigma_pr (same, of probe_d).
//     Go/no-go (paper section 3.1 end and Conclusions: judge the conditions from the
//     fluctuation of the receiver and the drogue): the fluctuation that the strategy's
//     bound carries (Theorem 1: B_1 from both; Theorem 2: B_2 from the probe's only;
//     Strategy 3 between: both), F = sqrt(sigma_dr^2 + sigma_pr^2) (Strategies 1, 3) or
//     sigma_pr (Strategy 2), must satisfy F <= nogo_ratio R_C, and at least
//     min_observe_samples measurements must have arrived. Otherwise HOLD: stay at standby
//     (logged reason) and observe again; a hold is not an attempt.
//  3. APPROACH: x of the reference ramps from the standby point at closing_speed_mps
//     (0.5-1 m/s, NASA AARD) towards p_eq.x + overrun_m, with that speed as velocity
//     feed-forward; y, z follow the law's aim (Eq. 7 / 13 / 16), rate-limited to
//     max_lateral_speed_mps. The live drogue of the tracking branch (Eqs. 13, 16) is the
//     drogue tracker's estimate predicted to the command's time, and its velocity is fed
//     forward (drogue_tracker.h; drogue_tracker = false: the last raw measurement, the
//     velocity then being the reference's own increments). The terminal time T is the first crossing of Delta x = 0
//     (Eq. 2) between two successive fresh valid measurements, interpolated linearly
//     in their image times; Delta p(T) is interpolated likewise (its x is 0). Success:
//     Delta R(T) = sqrt(dy^2 + dz^2) < R_C (Eqs. 5, 6). The law learns from Delta p(T)
//     (Eq. 8 / 14) unless |Delta p(T)| > abort_error_m.
//     Safety (paper Appendix A): the approach is aborted, and not learned from, when a
//     measured radial error exceeds abort_error_m, when no fresh valid measurement has
//     arrived for sensor_timeout_s, or when no crossing is seen before the ramp has
//     waited 5 s at its end.
//  4. RETREAT to the (updated) standby point at retreat_speed_mps; then the next attempt.
//     After the terminal time the attempt is over (paper section 4.2, step 3): on a success
//     the probe is in the drogue's coupling, so x of the reference stops at the probe's
//     terminal position and is held there for contact_hold_s (the contact), then the
//     retreat pulls the probe out; on a miss or an abort the receiver backs off at once:
//     x of the reference is put back to the probe's last measured position (never ahead
//     of it) and retreats from there, so the probe does not run on past the drogue.
// After the last attempt: DONE, holding standby.
//
// A measurement reaches the logic only when valid and finite (relative_d, probe_d,
// drogue_d): anything else counts as a dropout (rejected_samples()).
// Times: step(t, dt, m) takes the measurement available at t and returns the command
// for t + dt (the lockstep output stamped k + 1).
#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drogue_tracker.h"
#include "ilc.h"

namespace aar::guidance {

enum class Phase { Standby = 0, Observe = 1, Approach = 2, Retreat = 3, Hold = 4, Done = 5 };
const char* phase_name(Phase p);

struct CycleParams {
  int attempts = 5;
  double standby_m = 5.0;              // [m] standby distance behind the drogue equilibrium
  double observe_s = 10.0;             // [s]
  double closing_speed_mps = 0.6;      // [m/s] 0.5-1
  double rc_m = 0.2;                   // [m] criterion radius R_C (Table 1)
  double abort_error_m = 1.0;          // [m] safety limit (Appendix A)
  double start_s = 20.0;               // [s] earliest start of attempt 1's observation
  double cycle_s = 50.0;               // [s] attempt slots (Fig. 8)
  double transit_speed_mps = 1.0;      // [m/s] to the standby point
  double retreat_speed_mps = 1.0;      // [m/s] back to standby after T
  double max_lateral_speed_mps = 2.0;  // [m/s] rate limit of the y, z reference
  double overrun_m = 1.0;              // [m] the x ramp ends this far past p_eq.x
  double contact_hold_s = 2.0;         // [s] a successful attempt holds the contact this long
  double sensor_timeout_s = 0.5;       // [s] approach aborted without fresh data this long
  double nogo_ratio = 3.0;             // [-] go when F <= nogo_ratio R_C
  int min_observe_samples = 10;        // [-]
  double standby_tolerance_m = 0.5;    // [m]
  double settle_timeout_s = 20.0;      // [s]
  Eigen::Vector3d start_reference_d = Eigen::Vector3d(-8.0, 0.0, 0.0);  // [m] initial reference
  bool drogue_tracker = false;         // live drogue from the tracker (drogue_tracker.h); false: raw measurements
  TrackerParams tracker{};
};

/// Throws std::invalid_argument naming `where` for out-of-range values.
void validate(const CycleParams& p, const std::string& where);

struct MeasurementIn {
  bool valid = false;
  bool fresh = false;
  double measured_time = 0.0;                               // [s] image time
  Eigen::Vector3d relative_d = Eigen::Vector3d::Zero();     // [m] D, drogue minus probe
  Eigen::Vector3d probe_d = Eigen::Vector3d::Zero();        // [m] D
  Eigen::Vector3d drogue_d = Eigen::Vector3d::Zero();       // [m] D
};

struct AttemptResult {
  uint32_t attempt = 0;                // k, from 1
  int strategy = 0;
  double terminal_time = 0.0;          // [s] T (Eq. 2), or the abort time
  Eigen::Vector3d terminal_error_d = Eigen::Vector3d::Zero();  // [m] Delta p(T)
  double radial_error = 0.0;           // [m] Delta R(T) (Eq. 5)
  bool success = false;                // Eq. 6
  bool aborted = false;
  bool learned = false;
  Eigen::Vector3d r_bow_d = Eigen::Vector3d::Zero();  // after this attempt's update
  Eigen::Vector3d r_off_d = Eigen::Vector3d::Zero();
  std::string note;
};

struct Command {
  Eigen::Vector3d reference_d = Eigen::Vector3d::Zero();  // [m] D, r_pr
  Eigen::Vector3d velocity_d = Eigen::Vector3d::Zero();   // [m/s] D, feed-forward
  Phase phase = Phase::Standby;
  uint32_t attempt = 1;
};

struct Observation {
  int samples = 0;
  Eigen::Vector3d drogue_mean = Eigen::Vector3d::Zero();  // [m] p_eq
  double sigma_dr = 0.0;                                  // [m] radial fluctuation, drogue
  double sigma_pr = 0.0;                                  // [m] radial fluctuation, probe
  double fluctuation = 0.0;                               // [m] F
  bool go = false;
  std::string reason;
};

class DockingCycle {
 public:
  DockingCycle(const CycleParams& p, const IlcLaw& law, const std::string& where = "guidance");

  const Command& command() const { return cmd_; }  // the current (initially: stamped-0) command
  /// Advance from t to t + dt with the measurement available at t.
  const Command& step(double t, double dt, const MeasurementIn& m);

  /// The attempt finished during the last step(), if any.
  const std::optional<AttemptResult>& event() const { return event_; }
  /// Log lines produced during the last step() (phase changes, no-go reasons).
  const std::vector<std::string>& notes() const { return notes_; }
  const std::vector<AttemptResult>& results() const { return results_; }
  const IlcLaw& law() const { return law_; }
  const Observation& last_observation() const { return obs_; }
  const Eigen::Vector3d& equilibrium() const { return p_eq_; }
  const Eigen::Vector3d& last_relative() const { return last_rel_; }  // last usable measurement
  bool last_usable() const { return last_usable_; }
  long rejected_samples() const { return rejected_; }
  bool done() const { return cmd_.phase == Phase::Done; }

 private:
  struct Welford {
    int n = 0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), m2 = Eigen::Vector3d::Zero();
    void add(const Eigen::Vector3d& x);
    Eigen::Vector3d var() const;
  };

  Eigen::Vector3d standby_point() const;
  bool move_toward(const Eigen::Vector3d& target, double speed, double dt);
  void enter(Phase p, double t, const std::string& why);
  void finish_attempt(AttemptResult r, double t);
  void evaluate_observation(double t_next);
  void approach_step(double t, double dt, const MeasurementIn& m, bool usable);

  CycleParams p_;
  IlcLaw law_;
  DrogueTracker tracker_;
  Command cmd_;
  Phase phase_ = Phase::Standby;
  double phase_t0_ = 0.0;
  Eigen::Vector3d p_eq_ = Eigen::Vector3d::Zero();
  Welford obs_drogue_, obs_probe_;
  Observation obs_;
  // approach
  double x_start_ = 0.0;
  bool have_prev_ = false;
  double prev_t_ = 0.0;
  Eigen::Vector3d prev_rel_ = Eigen::Vector3d::Zero();
  double last_fresh_t_ = 0.0;
  double ramp_end_t_ = -1.0;
  double hold_until_ = -1.0;  // retreat: hold the reference until then (contact)
  // last usable measurement
  bool last_usable_ = false;
  Eigen::Vector3d last_rel_ = Eigen::Vector3d::Zero(), last_drogue_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_probe_ = Eigen::Vector3d::Zero();
  long rejected_ = 0;
  std::optional<AttemptResult> event_;
  std::vector<std::string> notes_;
  std::vector<AttemptResult> results_;
};

}  // namespace aar::guidance
