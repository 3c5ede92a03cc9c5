// aar-sensor: the vision-like relative-position sensor of one receiver (node.h).
#include <memory>

#include "aar/node.h"
#include "node.h"

int main(int argc, char** argv) {
  return aar::run_node(argc, argv, "sensor",
                       [] { return std::make_unique<aar::sensor::SensorNode>(); });
}
