#include "aar/schema.h"

namespace aar::schema {

// Owner: the recorder work (see README.md). Keys are added here as the feature grows.
std::vector<Param> recorder_section() { return {}; }

}  // namespace aar::schema
