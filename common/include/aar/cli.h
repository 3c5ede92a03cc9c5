#pragma once
// Command line shared by every aarsim executable:
//   --scenario FILE  --name NAME  [--domain N] [--run-dir DIR] [--debug] [--quiet]
#include <string>
#include <vector>

namespace aar {

struct CommonArgs {
  std::string scenario;
  std::string name;
  int domain = -1;            // -1: the scenario's run.domain
  std::string run_dir;        // empty: log to the console only
  bool debug = false;         // stretch every deadline (breakpoints)
  bool quiet = false;         // console shows warnings and errors only
  std::vector<std::string> extra;  // unparsed arguments (tool specific)
};

/// Parses argv. Returns -1 to go on, or an exit code (0 after --help, 2 on bad usage,
/// with the message printed). Unknown "--x" options are an error unless allow_extra.
int parse_common_args(int argc, char** argv, const std::string& prog, const std::string& what, CommonArgs& out,
                      bool allow_extra = false, bool name_required = true);

}  // namespace aar
