#pragma once
// Atmosphere node (role "atmosphere", one per run).
// In (stamped k, the bodies at t_k):
//   TankerState key 1; DrogueState for every scenario drogue id; ReceiverState for every
//   scenario receiver id. A state for an id the scenario does not know is logged once
//   (warning naming the topic and the id) and ignored.
// Out (stamped k+1, the air at t_{k+1}):
//   WindSample(BODY_DROGUE, id): points = [drogue centre, hose nodes 1..N]
//   WindSample(BODY_RECEIVER, id): points = [centre of gravity], with turb_rates p, q, r.
//   Each point carries density, temperature and speed of sound (ISA at its altitude).
//   Positions at t_{k+1} are extrapolated from the states at t_k: p + v dt (drogue centre
//   and receiver with their own velocity, hose nodes and tanker with the tanker's).
//   The stamped-0 samples (INIT) hold one point at the body's nominal position: tanker at
//   NED (0, 0, -h); drogue = tanker + mount + hose length along the 20.5 deg chord
//   (down and back); receiver cg = nominal drogue + start_d - probe_b (level flight).
// Errors: non-finite or absurd positions (|coordinate| > 1e7 m, altitude outside the
//   ISA's [-500, 20000] m), non-positive tanker airspeed/mass/span, or more than 127 hose
//   nodes throw aar::InputError naming topic, body id and step.
// Lost receiver: a ReceiverState with a non-finite field (idl/PROTOCOL.md "Receiver lost /
//   departure") is not an error: logged once, its WindSample holds one point with zero
//   wind and rates, position NaN, ISA air at the tanker's altitude; the air is not evaluated.
// Files: <run_dir>/atmosphere_summary.json (seed, intensities, scale lengths, circulation).
#include <cstdint>
#include <memory>
#include <map>
#include <set>
#include <vector>

#include "aar/node.h"
#include "atmosphere_model.h"

namespace aar::atmosphere {

/// The model configuration a scenario describes (atmosphere.*, tanker.*).
AtmosphereConfig config_from_scenario(const Scenario& sc);

/// Nominal positions used for the stamped-0 samples [m, NED] (drogues:
/// aar::nominal_drogue_ned, aar/convert.h).
Eigen::Vector3d nominal_tanker(const Scenario& sc);
Eigen::Vector3d nominal_receiver(const Scenario& sc, uint16_t receiver_id);

class AtmosphereNode : public Node {
 public:
  void declare(NodeContext& ctx) override;
  void configure(NodeContext& ctx) override;
  void initialize(NodeContext& ctx) override;
  void step(NodeContext& ctx, const StepInfo& s) override;
  void finish(NodeContext& ctx, bool completed) override;

 private:
  msg::WindPoint point(double t, const Eigen::Vector3d& p, const TankerPose& tk, bool rates,
                       const char* topic, uint16_t id, uint32_t k, bool turbulent,
                       NodeContext* outside_ok = nullptr);
  template <class T>
  void warn_unknown(NodeContext& ctx, const Input<T>& in, uint32_t k, const char* what);

  std::unique_ptr<AtmosphereModel> model_;
  std::vector<uint16_t> drogue_ids_, receiver_ids_;
  TankerPose nominal_tanker_;
  Input<msg::TankerState>* tanker_in_ = nullptr;
  Input<msg::DrogueState>* drogue_in_ = nullptr;
  Input<msg::ReceiverState>* receiver_in_ = nullptr;
  Output<msg::WindSample>* out_ = nullptr;
  std::set<std::pair<std::string, uint32_t>> warned_;
  std::set<uint16_t> lost_;  // receivers seen lost
  std::map<uint16_t, double> outside_field_;  // receiver id -> first time [s] outside the turbulence field
  bool turbulent_drogues_ = true, turbulent_receivers_ = true;  // atmosphere.turbulence.bodies
  double last_gamma_ = 0;
  uint32_t steps_ = 0;
};

}  // namespace aar::atmosphere
