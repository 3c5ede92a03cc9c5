#include "roles.h"

#include "../atmosphere/node.h"
#include "../fmu/node.h"
#include "../guidance/node.h"
#include "../receiver/node.h"
#include "../recorder/node.h"
#include "../replay/node.h"
#include "../sensor/node.h"
#include "../tanker/node.h"
#include "../test_participant/node.h"

namespace aar::federation {

std::map<std::string, NodeFactory> in_process_roles() {
  return {
      {"atmosphere", [] { return std::make_unique<atmosphere::AtmosphereNode>(); }},
      {"tanker", [] { return std::make_unique<tanker::TankerNode>(); }},
      {"receiver", [] { return std::make_unique<receiver::ReceiverNode>(); }},
      {"sensor", [] { return std::make_unique<sensor::SensorNode>(); }},
      {"guidance", [] { return std::make_unique<guidance::GuidanceNode>(); }},
      {"test", [] { return std::make_unique<test_participant::TestParticipantNode>(); }},
      {"fmu", [] { return std::make_unique<fmu::FmuNode>(); }},
  };
}

std::map<std::string, NodeFactory> all_roles() {
  auto r = in_process_roles();
  r["recorder"] = [] { return std::make_unique<recorder::RecorderNode>(); };
  r["replay"] = [] { return std::make_unique<replay::ReplayNode>(); };
  return r;
}

}  // namespace aar::federation
