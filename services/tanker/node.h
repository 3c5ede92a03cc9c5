#pragma once
// Tanker participant (role "tanker"): the tanker in straight, level flight and its
// hose-drogue units (HoseModel, one per tanker.drogues[] entry).
//
// Inputs stamped k: WindSample(BODY_DROGUE, drogue id) per drogue (points: drogue
// centre, hose nodes 1..N; fewer points: point 0 everywhere), ReceiverState per
// scenario receiver (the receiver whose `drogue` is a drogue's id drives its bow wave,
// from ReceiverState.forebody_ned and the tanker's own position at t_k).
// Outputs stamped k+1: TankerState (tanker_id 1) and DrogueState per drogue, whose
// drogue frame origin is the undisturbed equilibrium computed at start (still air). With
// tanker.settle_in_first_wind the hose is re-set at step 0 to its equilibrium in the wind
// stamped 0, so a mean wind (e.g. the tanker's downwash) does not start a transient.
// Contact (model/contact.h, idl/PROTOCOL.md "Contact"): from ReceiverState.probe_ned and
// the drogue's own state, per drogue: bow wave while the probe is behind the drogue plane,
// none after the terminal time; a captured drogue is held by the probe until the retreat
// releases it. A non-finite ReceiverState means the receiver is lost (PROTOCOL.md): no bow
// wave, no contact, no clearance check from it (logged once), the run goes on.
// Refused inputs (aar::InputError): non-finite or absurd wind (tanker.max_wind_mps),
// a receiver forebody within tanker.hose_clearance_m of a
// hose node ("inside the hose") is recorded as a hose strike (tanker_summary.json) and the run
// goes on. A non-finite model state stops the run.
#include <Eigen/Core>

#include <memory>
#include <vector>

#include "aar/node.h"
#include "contact.h"
#include "hose_model.h"

namespace aar::tanker {

class TankerNode : public Node {
 public:
  void declare(NodeContext& ctx) override;
  void configure(NodeContext& ctx) override;
  void initialize(NodeContext& ctx) override;
  void step(NodeContext& ctx, const StepInfo& s) override;
  void finish(NodeContext& ctx, bool completed) override;

 private:
  struct Drogue {
    uint16_t id = 0;
    uint16_t receiver_id = 0;  // 0: no receiver behind this drogue
    std::unique_ptr<HoseModel> model;
    Eigen::Vector3d mount_T;
    Eigen::Vector3d origin_T;  // undisturbed equilibrium of the drogue centre
    double equilibrium_angle = 0.0;
    Eigen::Vector3d last_bow_T = Eigen::Vector3d::Zero();
    ContactTracker contact;
    bool receiver_lost = false;
    // Hose strike (an outcome, not a failure: README "Hose strike"): the receiver's
    // forebody point came within tanker.hose_clearance_m of a hose node.
    struct Strike {
      long steps = 0;        // steps with the forebody inside the clearance
      double t_first = 0.0;  // [s]
      int node = 0;          // node of the first strike
      double min_dist = 0.0; // [m] closest approach over all strikes
    } strike;
  };
  Input<msg::WindSample>* wind_in_ = nullptr;
  Input<msg::ReceiverState>* receiver_in_ = nullptr;
  Output<msg::TankerState>* tanker_out_ = nullptr;
  Output<msg::DrogueState>* drogue_out_ = nullptr;
  std::vector<Drogue> drogues_;
  double speed_ = 120.0, altitude_ = 3000.0, mass_ = 0.0, span_ = 0.0;
  double bow_scale_ = 1.0, max_wind_ = 100.0, clearance_ = 1.0;
  bool bow_wave_ = true;
  bool settle_first_ = true;
  double cpu_s_ = 0.0;         // wall time spent in step()
  double thread_cpu_s_ = 0.0;  // thread CPU time spent in step()
  uint32_t steps_ = 0;

  Eigen::Vector3d tanker_ned(double t) const;
  void publish(NodeContext& ctx, double t_out);
};

}  // namespace aar::tanker
