#pragma once
// The nonlinear F-16 receiver: F16Model + actuators + ProbeAutopilot, integrated over
// each lockstep step by CVODE (SUNDIALS 6.4; Adams-Moulton with fixed-point iteration,
// the model is not stiff: fastest pole the 20.2 rad/s actuators). The autopilot runs once
// per step at t_k (commands held over the step, as a 100 Hz flight computer would); the
// integrator is re-initialised at every step because the inputs jump there.
// At construction the aircraft is trimmed (trim_level) at (speed, altitude, xcg) with the
// given air data, the autopilot designed on the linearization, and the cg placed so that
// the probe tip sits at start_probe_ned.
#include <memory>
#include <string>

#include "autopilot.h"
#include "f16_model.h"
#include "receiver_model.h"

namespace aar::receiver {

struct F16ReceiverConfig {
  std::string data_file = default_f16_data_path();
  double xcg = 0.35;                                    // fraction of cbar
  double speed_mps = 120.0;                             // trim true airspeed
  double altitude_m = 3000.0;                           // trim altitude
  AirData air{0.909, 328.58};                           // trim air data (ISA 3000 m)
  Eigen::Vector3d probe_b{6.06, 0.54, -0.86};           // [m] body axes
  Eigen::Vector3d forebody_b{3.86, 0.0, -0.86};         // [m] body axes
  Eigen::Vector3d start_probe_ned{0.0, 0.0, -3000.0};   // [m] initial probe tip, NED
  AutopilotConfig autopilot{};                          // probe_b is copied from above
  bool autopilot_on = true;                             // false: controls stay at trim
  double rtol = 1e-8;                                   // CVODE relative tolerance
};

class F16Receiver : public ReceiverModel {
 public:
  explicit F16Receiver(const F16ReceiverConfig& cfg);
  ~F16Receiver() override;
  F16Receiver(const F16Receiver&) = delete;
  F16Receiver& operator=(const F16Receiver&) = delete;

  void step(const ReceiverInputs& in, double dt) override;
  ReceiverOutputs outputs() const override;
  std::string describe() const override;

  const StateVec& state() const { return x_; }
  const TrimResult& trim() const { return trim_; }
  const ProbeAutopilot& autopilot() const { return *ap_; }
  const Controls& last_command() const { return cmd_; }
  double time() const { return t_; }
  long rhs_evaluations() const;

 private:
  struct Cvode;
  F16ReceiverConfig cfg_;
  F16Model model_;
  TrimResult trim_;
  std::unique_ptr<ProbeAutopilot> ap_;
  StateVec x_;
  Controls cmd_;
  Wind wind_;
  AirData air_;
  double t_ = 0.0;
  std::unique_ptr<Cvode> cv_;
};

}  // namespace aar::receiver
