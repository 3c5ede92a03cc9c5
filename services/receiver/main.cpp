// aar-receiver: one receiver aircraft (F-16 with autopilot, or the reduced model) (node.h).
#include <memory>

#include "aar/node.h"
#include "node.h"

int main(int argc, char** argv) {
  return aar::run_node(argc, argv, "receiver",
                       [] { return std::make_unique<aar::receiver::ReceiverNode>(); });
}
