#include "aar/schema.h"

namespace aar::schema {

std::vector<Param> run_section() {
  using T = Type;
  return {
      {"name", T::String, "unnamed", 0, 0, "", "scenario name (run folder, run id)"},
      {"description", T::String, "\"\"", 0, 0, "", "one line saying what the scenario is for"},
      {"seed", T::Seed, "1", 0, 0, "", "master seed; every random process derives its own seed from it unless set"},
      {"run", T::Section, "", 0, 0, "", "stepping and federation settings"},
      {"run.dt_s", T::Float, "0.01", 1e-4, 1.0, "s", "lockstep step length"},
      {"run.duration_s", T::Float, "300", 0.0, 1e6, "s", "simulated time of the run"},
      {"run.domain", T::Int, "0", 0, 232, "", "DDS domain id (campaigns and tests use distinct ones)"},
      {"run.join_timeout_s", T::Float, "30", 0.1, 3600, "s", "time the master waits for the roster to complete"},
      {"run.step_deadline_s", T::Float, "5", 0.01, 3600, "s", "a participant that takes longer for one step aborts the run"},
      {"run.regrant_s", T::Float, "0.1", 0.005, 10, "s", "re-publish the current grant after this long without progress"},
      {"run.window_steps", T::Int, "1", 1, 16, "",
       "steps a participant may run ahead of the slowest one (1: strict lockstep); results are the same "
       "bits for every value (PROTOCOL.md, window mode)"},
      {"run.pace", T::Float, "0", 0.0, 1e6, "",
       "real-time pacing: 0 as fast as possible; X > 0 simulated time runs at X times wall time (the time "
       "master releases each grant at its due time; results are the same bits; summary.json run.pace)"},
      {"run.progress_interval_s", T::Float, "1", 0.05, 3600, "s", "wall time between progress lines of the master"},
      {"run.qos_profile", T::String, "local", 0, 0, "",
       "QoS/transport profile file deploy/qos/<name>.xml (local: shared memory + UDP; udp: UDP only; "
       "discovery: discovery-server client)"},
      {"run.discovery_server", T::String, "\"\"", 0, 0, "", "IP:port of a Fast DDS discovery server (profile 'discovery')"},
      {"run.recorder", T::Bool, "false", 0, 0, "", "add the recorder participant to the roster"},
      {"view", T::Section, "", 0, 0, "",
       "live 3D view in the browser (services/viewer): a read-only DDS subscriber, not on the roster"},
      {"view.enabled", T::Bool, "false", 0, 0, "", "deploy/aar run starts the viewer (as --view does)"},
      {"view.port", T::Int, "0", 0, 65535, "", "TCP port of the page on 127.0.0.1 (0: a free one, printed)"},
      {"view.rate_hz", T::Float, "30", 1, 120, "Hz", "display rate: state pushed to the browser at most this often"},
  };
}

std::vector<Param> participants_section() {
  using T = Type;
  return {
      {"participants", T::List, "", 0, 0, "",
       "explicit roster (test federations); when absent the roster is derived from tanker and receivers",
       {}, true},
      {"participants[].name", T::String, "", 0, 0, "", "unique participant name"},
      {"participants[].role", T::String, "", 0, 0, "", "role of the participant",
       {"time_master", "atmosphere", "tanker", "receiver", "sensor", "guidance", "recorder", "replay", "test"}},
      {"participants[].vehicle_id", T::Int, "0", 0, 65535, "", "receiver or drogue id it serves"},
      {"participants[].host", T::String, "local", 0, 0, "", "host the participant runs on"},
      {"participants[].test", T::Section, "", 0, 0, "", "behaviour of a scripted test participant", {}, true},
      {"participants[].test.mode", T::String, "counter", 0, 0, "",
       "counter: value(k+1) = value(k) + 1 + sum of the others' values at k mod 1000003; sum: "
       "(own + others + index) mod 1000003; idle: no data topics (barrier benchmarks)",
       {"counter", "sum", "idle"}},
      {"participants[].test.initial", T::Int, "0", -1e9, 1e9, "", "value stamped 0"},
      {"participants[].test.hang_at_step", T::Int, "-1", -1, 1e9, "", "stop answering (alive, hung) at this step; -1 never"},
      {"participants[].test.fail_at_step", T::Int, "-1", -1, 1e9, "", "report an error at this step; -1 never"},
      {"participants[].test.exit_at_step", T::Int, "-1", -1, 1e9, "", "exit abruptly at this step; -1 never"},
      {"participants[].test.work_us", T::Int, "0", 0, 1e7, "us", "busy work per step"},
      {"participants[].test.finish_s", T::Float, "0", 0, 60, "s",
       "time spent writing results after STOP (teardown tests: the master waits for it to leave)"},
      {"participants[].test.repeat_writes", T::Int, "1", 1, 4, "",
       "write every output sample this many times (identical repeats of the owner: not a conflict)"},
      {"participants[].test.seed", T::Seed, "", 0, 0, "", "seed of the participant's noise term"},
  };
}

}  // namespace aar::schema
