#pragma once
// A small reusable pool for the agents of one update instant (and the information exchange's
// per-agent work before them): the threads are started once per closed loop, not once per
// instant, so a 1000-UAV flight does not spawn 2 x 216 threads. Tasks are handed out one index at
// a time from a shared counter, so an agent that solves and one that only holds its plan balance
// out. Which thread runs which index does not matter: each task writes only its own slots, so
// results are identical for any thread count.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace etdmpc::mpc {

class ThreadPool {
 public:
  /// `threads` >= 1 in all, the calling thread included (threads - 1 workers are started).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs body(k) once for every k in [0, count) on the workers and the calling thread, and
  /// returns when all are done. If some body throws, the others still run and the first
  /// exception is rethrown here. Not reentrant: one for_each at a time per pool.
  void for_each(int count, const std::function<void(int)>& body);

 private:
  void work_on_batch();
  void worker_loop();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  std::uint64_t generation_ = 0;  ///< bumped per for_each; workers wait for a new one
  int busy_workers_ = 0;          ///< workers still inside the current batch
  bool stopping_ = false;
  // The current batch (written under mutex_ before generation_ is bumped).
  const std::function<void(int)>* body_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};
  std::exception_ptr failure_;
  std::mutex failure_mutex_;
};

/// parallel_for over independent tasks on a pool made for the call: for coarse jobs (whole
/// flights, study cells) where starting threads costs nothing by comparison.
template <typename Body>
void parallel_for(int count, int threads, Body&& body) {
  threads = std::max(1, std::min(threads, count));
  if (threads == 1) {
    for (int k = 0; k < count; ++k) body(k);
    return;
  }
  ThreadPool pool(threads);
  pool.for_each(count, [&body](int k) { body(k); });
}

}  // namespace etdmpc::mpc
