// aar::OneAtATime (aar/one_at_a_time.h): the DDS runtime runs a participant's protocol and
// step on whichever Fast DDS thread delivers a sample, one thread at a time, and no thread
// ever waits. Checked here without DDS, with plain threads.
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "aar/one_at_a_time.h"

// Many threads request runs at once: no two runs overlap, and the requests made last are
// still served (the last run saw every request), although most requests return at once.
TEST(OneAtATime, RunsNeverOverlapAndEveryRequestIsFollowedByARun) {
  aar::OneAtATime one;
  std::atomic<int> inside{0};
  std::atomic<int> overlaps{0};
  std::atomic<uint64_t> posted{0};
  uint64_t seen = 0;  // posted as the latest run saw it (touched inside runs only)
  uint64_t runs = 0;
  auto f = [&] {
    if (inside.fetch_add(1) != 0) overlaps.fetch_add(1);
    seen = posted.load();
    for (volatile int i = 0; i < 200; ++i) {
    }
    ++runs;
    inside.fetch_sub(1);
  };
  constexpr int threads = 4, requests = 20000;
  std::vector<std::thread> ts;
  for (int t = 0; t < threads; ++t)
    ts.emplace_back([&] {
      for (int i = 0; i < requests; ++i) {
        posted.fetch_add(1);
        one.run(f);
      }
    });
  for (auto& t : ts) t.join();
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_EQ(seen, static_cast<uint64_t>(threads) * requests) << "a request was not followed by a run";
  EXPECT_GE(runs, 1u);
  EXPECT_LE(runs, static_cast<uint64_t>(threads) * requests);
  std::printf("%d requests from %d threads served by %llu runs\n", threads * requests, threads,
              static_cast<unsigned long long>(runs));
}

// A request made from inside a run (a step's write delivered back to this process on the
// same thread) returns at once and is served by one more run afterwards: no self-deadlock.
TEST(OneAtATime, ARequestFromInsideARunIsServedByTheNextRun) {
  aar::OneAtATime one;
  int runs = 0;
  std::function<void()> f = [&] {
    ++runs;
    if (runs == 1) one.run(f);  // returns at once: this thread is running
    EXPECT_LE(runs, 2);
  };
  one.run(f);
  EXPECT_EQ(runs, 2);
}

// While a run is in progress on one thread, a request from another thread returns without
// waiting for it (the run here waits until that request has returned: if the request
// waited for the run, neither would finish and the test would hang, not pass), and the
// running thread serves it.
TEST(OneAtATime, ARequestDuringARunOnAnotherThreadDoesNotWait) {
  aar::OneAtATime one;
  std::mutex m;
  std::condition_variable cv;
  bool started = false, returned = false;
  int runs = 0;
  auto f = [&] {
    std::unique_lock<std::mutex> l(m);
    ++runs;
    if (runs == 1) {
      started = true;
      cv.notify_all();
      cv.wait(l, [&] { return returned; });
    }
  };
  std::thread runner([&] { one.run(f); });
  {
    std::unique_lock<std::mutex> l(m);
    cv.wait(l, [&] { return started; });
  }
  one.run(f);  // must return while the runner's first run is still waiting
  {
    std::lock_guard<std::mutex> l(m);
    returned = true;
    cv.notify_all();
  }
  runner.join();
  EXPECT_EQ(runs, 2);
}
