// aar-guidance: the ILC docking guidance of one receiver (node.h).
#include <memory>

#include "aar/node.h"
#include "node.h"

int main(int argc, char** argv) {
  return aar::run_node(argc, argv, "guidance",
                       [] { return std::make_unique<aar::guidance::GuidanceNode>(); });
}
