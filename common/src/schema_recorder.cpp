#include "aar/schema.h"

namespace aar::schema {

// Owner: the recorder work (services/recorder, services/replay). The recorder joins the
// roster when run.recorder is true (derived roster) or when an explicit participants:
// list names a participant with role "recorder".
std::vector<Param> recorder_section() {
  using T = Type;
  return {
      {"recorder", T::Section, "", 0, 0, "", "recording of a run to one MCAP file (aar-recorder) and replay (aar-replay)"},
      {"recorder.file", T::String, "recording.mcap", 0, 0, "", "file name of the recording in the run folder"},
      {"recorder.chunk_bytes", T::Int, "1048576", 4096, 1e9, "bytes",
       "close the open MCAP chunk when its records reach this size (a crash loses at most the open chunk)"},
      {"recorder.chunk_steps", T::Int, "500", 0, 1e9, "",
       "also close the open chunk every this many steps (0: by size only); bounds the simulated time a crash loses"},
      {"recorder.fsync", T::Bool, "false", 0, 0, "", "fsync() every chunk (survives a power loss; slower)"},
      {"recorder.topics", T::String, "\"\"", 0, 0, "",
       "comma-separated topics to record (aar/WindSample or WindSample); empty: every data topic the roster publishes"},
      {"recorder.replay_file", T::String, "\"\"", 0, 0, "",
       "MCAP recording aar-replay publishes from (path relative to the working directory)"},
      {"recorder.replay_topics", T::String, "\"\"", 0, 0, "",
       "comma-separated topics aar-replay publishes from recorder.replay_file, stamped as recorded"},
  };
}

}  // namespace aar::schema
