#include "aar/node.h"
#include "node.h"

int main(int argc, char** argv) {
  return aar::run_node(argc, argv, "recorder", [] { return std::make_unique<aar::recorder::RecorderNode>(); });
}
