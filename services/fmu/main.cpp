// aar-fmu: an FMI 2.0 co-simulation FMU in one service's place (node.h, README.md).
// A crashing FMU (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) takes this process down; before
// it goes, one line on stderr (the participant's console file) says which FMU and which
// call, then the signal is raised again, so the run ends like any participant failure.
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <memory>

#include "aar/node.h"
#include "node.h"

namespace {
void on_crash(int sig) {
  char buf[512];
  const char* name = sig == SIGSEGV ? "SIGSEGV" : sig == SIGBUS ? "SIGBUS" : sig == SIGFPE ? "SIGFPE"
                     : sig == SIGILL ? "SIGILL" : "SIGABRT";
  const char* call = aar::fmu::FmuNode::current_call();
  size_t n = 0;
  auto put = [&](const char* s) {
    const size_t l = strlen(s);
    const size_t m = l < sizeof buf - n ? l : sizeof buf - n;
    memcpy(buf + n, s, m);
    n += m;
  };
  put("aar-fmu: the FMU crashed (");
  put(name);
  put(") in ");
  put(call);
  put("\n");
  ssize_t w = write(STDERR_FILENO, buf, n);
  (void)w;
  signal(sig, SIG_DFL);
  raise(sig);
}
}  // namespace

int main(int argc, char** argv) {
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) signal(s, on_crash);
  return aar::run_node(argc, argv, "fmu", [] { return std::make_unique<aar::fmu::FmuNode>(); });
}
