// aar-atmosphere: ISA, Dryden turbulence, gust and tanker wake at every body point (node.h).
#include <memory>

#include "aar/node.h"
#include "node.h"

int main(int argc, char** argv) {
  return aar::run_node(argc, argv, "atmosphere",
                       [] { return std::make_unique<aar::atmosphere::AtmosphereNode>(); });
}
