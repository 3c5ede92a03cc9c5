// aar-federation: the in-process composition of every aarsim service (no DDS), with
// the same stepping semantics and results as the distributed federation.
//   aar-federation --scenario FILE [--run-dir DIR] [--quiet]
#include "roles.h"

int main(int argc, char** argv) { return aar::run_in_process(argc, argv, aar::federation::in_process_roles()); }
