// Compiled only to list the headers the node API pulls in (node_api_no_dds.cmake fails
// the build if any Fast DDS header other than the generated types' fixed_size_string is
// among them).
#include "aar/lockstep.h"
#include "aar/node.h"
#include "aar/wiring.h"

namespace aar::test {
int node_api_probe() { return 0; }
}  // namespace aar::test
