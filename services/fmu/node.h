#pragma once
// FMU node (role "fmu"): an FMI 2.0 co-simulation FMU in one service's place
// (receivers[i].<place>.fmu, place = sensor or guidance; README.md).
// In:  the topic fields its `inputs` mapping names, each with its key, stamped k: set as
//      the FMU's inputs at t_k (fmi2SetReal/Integer/Boolean).
// Out: the topic fields its `outputs` mapping names, one sample per (topic, key), stamped
//      k+1: the FMU's outputs after fmi2DoStep(t_k, dt). Fields the mapping does not name
//      are zero / false. Initial samples (stamped 0): the outputs after initialization.
// Place sensor: also the sensor's truth-<receiver_id>.csv, exactly as aar-sensor writes
//      it (it records the true scene, not the model), so results and plots work unchanged.
// Validation (declare(), so aar-scenario refuses before anything starts, exit 2): the FMU
//      file, its model description, co-simulation, the binary for this platform, every
//      mapped variable's existence, causality, type and unit (model/binding.h).
// Files: the FMU is extracted into <run_dir>/fmu-<name>-XXXXXX/ and that folder removed
//      when the node ends (a crashed FMU leaves it behind, for a look at what ran).
// Failure: an FMI status other than fmi2OK / fmi2Warning ends the run naming the FMU,
//      the call and the status; a non-finite Real output too.
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "aar/node.h"
#include "fields.h"
#include "instance.h"
#include "model_description.h"

namespace aar::fmu {

class FmuNode : public Node {
 public:
  ~FmuNode() override;
  void declare(NodeContext& ctx) override;
  void configure(NodeContext& ctx) override;
  void initialize(NodeContext& ctx) override;
  void step(NodeContext& ctx, const StepInfo& s) override;
  void finish(NodeContext& ctx, bool completed) override;

  /// What the FMU is doing now, for a crash report ("fmi2DoStep from t = ... s").
  static const char* current_call();

 private:
  struct Port {  // one (topic, key) sample read or written per step
    const Topic* topic = nullptr;
    uint32_t key = 0;
  };
  struct Link {  // one mapped variable
    size_t port = 0;          // index into in_ports_ / out_ports_
    const Field* field = nullptr;
    fmi2ValueReference vr = 0;
    VarType type = VarType::Real;
    std::string variable;
  };
  struct Parameter {
    Variable var;
    std::string text;
    double number = 0.0;
  };
  void plan(NodeContext& ctx);
  void publish(uint32_t stamp_k, double t);
  size_t port_index(std::vector<Port>& ports, const Topic* t, uint32_t key);

  std::string section_, fmu_path_, fmu_name_, place_;
  uint16_t receiver_id_ = 0, drogue_id_ = 0;
  ModelDescription md_;
  std::vector<Port> in_ports_, out_ports_;
  std::vector<Link> inputs_, outputs_;
  std::vector<Parameter> parameters_;
  std::map<std::string, std::unique_ptr<InPort>> readers_;   // by topic name
  std::map<std::string, std::unique_ptr<OutPort>> writers_;  // by topic name
  std::unique_ptr<Instance> fmu_;
  // value references per type, in link order
  std::vector<fmi2ValueReference> in_real_, in_int_, in_bool_, out_real_, out_int_, out_bool_;
  // place sensor: the truth file
  InPort* truth_drogue_ = nullptr;
  InPort* truth_receiver_ = nullptr;
  std::FILE* truth_ = nullptr;
  bool lost_ = false;
  spdlog::logger* log_ = nullptr;
};

}  // namespace aar::fmu
