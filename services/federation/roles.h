#pragma once
// The node of every service role, for the in-process composition (aar-federation) and
// for the roster's wiring (aar-scenario --wiring, the check before a run).
#include <map>
#include <string>

#include "aar/node.h"

namespace aar::federation {

/// Roles an in-process composition can hold (the physics services and the test
/// participant).
std::map<std::string, NodeFactory> in_process_roles();
/// Every role this build has a node for (adds the recorder and the replay).
std::map<std::string, NodeFactory> all_roles();

}  // namespace aar::federation
