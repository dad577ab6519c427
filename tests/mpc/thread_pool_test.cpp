#include "mpc/thread_pool.hpp"

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace etdmpc::mpc {
namespace {

TEST(ThreadPool, RunsEveryIndexExactlyOnceBatchAfterBatch) {
  for (int threads : {1, 2, 3, 8}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int count : {0, 1, 2, 7, 100, 1000}) {
      std::vector<std::atomic<int>> runs(static_cast<std::size_t>(count));
      pool.for_each(count, [&](int k) { ++runs[k]; });
      for (int k = 0; k < count; ++k) EXPECT_EQ(runs[k].load(), 1) << threads << " " << count;
    }
  }
}

TEST(ThreadPool, UsesMoreThanOneThreadWhenItHasThem) {
  ThreadPool pool(2);
  std::atomic<int> inside{0}, overlapped{0};
  // Each task waits (bounded) for another to be running at the same time: only two threads
  // running at once can see that.
  pool.for_each(2, [&](int) {
    ++inside;
    for (int spin = 0; spin < 2000000 && inside.load() < 2; ++spin) std::this_thread::yield();
    if (inside.load() == 2) ++overlapped;
  });
  EXPECT_EQ(overlapped.load(), 2);
}

TEST(ThreadPool, RethrowsTheFirstFailureAfterRunningTheRest) {
  ThreadPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.for_each(50,
                             [&](int k) {
                               ++ran;
                               if (k == 7) throw std::runtime_error("task 7");
                             }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 50);
  // The pool is still usable afterwards.
  std::atomic<int> again{0};
  pool.for_each(10, [&](int) { ++again; });
  EXPECT_EQ(again.load(), 10);
}

TEST(ThreadPool, RefusesZeroThreads) { EXPECT_THROW(ThreadPool(0), std::invalid_argument); }

TEST(ParallelFor, CoversEveryIndex) {
  std::vector<int> out(33, 0);
  parallel_for(33, 4, [&](int k) { out[k] = k * k; });
  for (int k = 0; k < 33; ++k) EXPECT_EQ(out[k], k * k);
}

}  // namespace
}  // namespace etdmpc::mpc
