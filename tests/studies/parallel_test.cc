// ParallelFor: every index once, on any number of threads, and the same
// exception whatever the number of threads.
#include "parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mobman/model/errors.h"

namespace mobman {
namespace {

TEST(ParallelFor, CallsEveryIndexOnce) {
  for (int jobs : {1, 2, 7, 64}) {
    std::vector<std::atomic<int>> calls(100);
    ParallelFor(calls.size(), jobs, [&](size_t i) { ++calls[i]; });
    for (size_t i = 0; i < calls.size(); ++i) EXPECT_EQ(calls[i], 1) << i << " jobs " << jobs;
  }
  ParallelFor(0, 3, [](size_t) { FAIL() << "no index"; });
}

TEST(ParallelFor, RethrowsTheLowestFailingIndexAfterEveryWorkerStopped) {
  for (int jobs : {1, 2, 4}) {
    std::atomic<int> running{0}, started{0};
    try {
      ParallelFor(50, jobs, [&](size_t i) {
        ++running;
        ++started;
        // Each index takes 5 ms, far longer than the throw's unwinding to
        // the worker's catch (microseconds; about a millisecond under the
        // sanitizers): an index of no cost let another worker run a dozen
        // more in that time, and the bound below failed 1 run in 5.
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        if (i == 7 || i == 20) {
          --running;
          throw std::runtime_error("index " + std::to_string(i));
        }
        --running;
      });
      FAIL() << "no exception, jobs " << jobs;
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "index 7") << "jobs " << jobs;
    }
    EXPECT_EQ(running, 0);  // every worker had stopped
    // No index starts after the failure is seen: at most one more per
    // other worker than the 8 up to the failing one.
    EXPECT_LE(started, 8 + 2 * (jobs - 1)) << "jobs " << jobs;
  }
}

TEST(ParallelFor, RefusesNoWorker) {
  try {
    ParallelFor(3, 0, [](size_t) {});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "jobs = 0, expected >= 1");
  }
}

}  // namespace
}  // namespace mobman
