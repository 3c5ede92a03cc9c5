#include "aar/cli.h"

#include <CLI/CLI.hpp>
#include <iostream>

#include "aar/exit_codes.h"

namespace aar {

int parse_common_args(int argc, char** argv, const std::string& prog, const std::string& what, CommonArgs& out,
                      bool allow_extra, bool name_required) {
  CLI::App app{prog + ": " + what};
  app.name(prog);
  app.add_option("--scenario", out.scenario, "scenario file (YAML)")->required()->check(CLI::ExistingFile);
  auto* n = app.add_option("--name", out.name, "participant name in the scenario's roster");
  if (name_required) n->required();
  app.add_option("--domain", out.domain, "DDS domain id (overrides run.domain)")->check(CLI::Range(0, 232));
  app.add_option("--run-dir", out.run_dir, "run folder for logs and result files");
  app.add_flag("--debug", out.debug, "stretch deadlines (for breakpoints)");
  app.add_flag("--quiet", out.quiet, "console: warnings and errors only");
  if (allow_extra) app.allow_extras();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app.help();
    return exit_code::ok;
  } catch (const CLI::ParseError& e) {
    std::cerr << prog << ": " << e.what() << "\n(run " << prog << " --help for usage)\n";
    return exit_code::bad_input;
  }
  out.extra = app.remaining();
  return -1;
}

}  // namespace aar
