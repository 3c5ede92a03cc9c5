// aar-time-master --scenario FILE [--name time-master] [--domain N] [--run-dir DIR] [--debug]
#include <iostream>

#include "aar/cli.h"
#include "aar/exit_codes.h"
#include "aar/log.h"
#include "aar/run_record.h"
#include "master.h"

int main(int argc, char** argv) {
  aar::CommonArgs args;
  int rc = aar::parse_common_args(argc, argv, "aar-time-master", "the lockstep time master of an aarsim run", args,
                                  false, false);
  if (rc >= 0) return rc;
  try {
    aar::Scenario sc = aar::Scenario::load(args.scenario);
    if (args.domain >= 0) sc.set_domain(args.domain);
    const aar::RosterEntry* self = nullptr;
    for (const auto& e : sc.roster())
      if (e.role == "time_master" && (args.name.empty() || e.name == args.name)) self = &e;
    if (!self) {
      std::cerr << "aar-time-master: no time_master participant" << (args.name.empty() ? "" : " '" + args.name + "'")
                << " in the roster of " << args.scenario << "\n";
      return aar::exit_code::bad_input;
    }
    auto log = aar::make_logger(self->name, args.run_dir, args.quiet);
    aar::Participant dds(sc.domain(), sc.get<std::string>("run.qos_profile"), self->name,
                         aar::security_for(sc, self->name, log));
    aar::RunRecord record(args.run_dir, self->name);
    aar::time_master::TimeMaster master(sc, *self, log, dds, args.debug, &record, args.run_dir);
    int code = master.run();
    log->flush();
    return code;
  } catch (const aar::ScenarioError& e) {
    std::cerr << "aar-time-master: " << e.what() << "\n";
    return aar::exit_code::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "aar-time-master: " << e.what() << "\n";
    return aar::exit_code::internal;
  }
}
