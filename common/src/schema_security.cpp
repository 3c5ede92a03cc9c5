#include "aar/schema.h"

namespace aar::schema {

// Owner: the security work (see README.md). Keys are added here as the feature grows.
std::vector<Param> security_section() { return {}; }

}  // namespace aar::schema
