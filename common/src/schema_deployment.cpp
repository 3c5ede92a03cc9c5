#include "aar/schema.h"

namespace aar::schema {

// Owner: the deployment work (see README.md). Keys are added here as the feature grows.
std::vector<Param> deployment_section() { return {}; }

}  // namespace aar::schema
