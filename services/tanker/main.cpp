// aar-tanker: the tanker and its hose-drogue units in a federation (node.h).
#include "node.h"

int main(int argc, char** argv) {
  return aar::run_node(argc, argv, "tanker", [] { return std::make_unique<aar::tanker::TankerNode>(); });
}
