#pragma once
// Runs a routine on whichever thread asks for it, one thread at a time, and never makes a
// thread wait (the DDS runtime's use: a Fast DDS listener, called with its reader's lock
// held, runs the participant's protocol and step, and the routine takes other readers'
// locks; a listener waiting for a thread that waits for its reader's lock would deadlock).
//
// A thread that finds the routine running on another thread counts its request and
// returns; the running thread runs the routine again, once for every request that came in
// meanwhile. So every request is followed by a complete run that starts after it was made,
// and no two runs overlap. One atomic counter: the requests not yet served (the running
// thread's own included); the thread that moves it from 0 runs.
#include <atomic>
#include <cstdint>

namespace aar {

class OneAtATime {
 public:
  /// Requests a run of `f`: runs it on this thread (again while requests came in), or,
  /// when another thread is running it, leaves the request to that thread and returns.
  template <class F>
  void run(F&& f) {
    if (requests_.fetch_add(1, std::memory_order_acq_rel) != 0) return;
    uint64_t served = 1;
    while (true) {
      f();
      const uint64_t left = requests_.fetch_sub(served, std::memory_order_acq_rel) - served;
      if (left == 0) return;
      served = left;  // requests made while f ran: one more run serves them all
    }
  }

 private:
  std::atomic<uint64_t> requests_{0};
};

}  // namespace aar
