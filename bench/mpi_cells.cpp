#include "bench/mpi_cells.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "bench/machine_info.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;
// The messages, JSON texts (a cell's line is JSON already, and a few hundred bytes of framing per
// cell are nothing beside its seconds of flying):
//   worker thread -> rank 0: {"slot": s, "line": <its last cell's line or null>[, "error": "..."]}
//   rank 0 -> worker:        {"slot": s, "cell": <the next cell, or -1: no more>}
//   worker -> rank 0:        {"bye": true} once all of its threads have had their -1.
constexpr auto kPollPause = std::chrono::milliseconds(1);

/// Rank 0: its own threads take cells from the queue; its calling thread answers the others.
class HandOut {
 public:
  HandOut(const mpi::World& world, const CellStore& store, std::vector<int> order, int threads,
          const std::function<json(int)>& measure,
          const std::function<void(int, const json&)>& finished)
      : world_(world),
        store_(store),
        queue_(order.begin(), order.end()),
        threads_(threads),
        measure_(measure),
        finished_(finished),
        shares_(static_cast<std::size_t>(world.size())) {}

  std::vector<RankShare> run() {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads_; ++t) pool.emplace_back([this] { measure_here(); });
    int byes = 0;
    while (byes < world_.size() - 1) {
      const std::optional<mpi::Message> message = world_.poll();
      if (!message) {
        std::this_thread::sleep_for(kPollPause);
        continue;
      }
      const json request = json::parse(message->text);
      if (request.contains("bye")) {
        ++byes;
        continue;
      }
      int cell = -1;
      {
        const std::lock_guard lock(mutex_);
        try {
          if (!request.at("line").is_null()) keep(message->from, request.at("line"));
        } catch (...) {
          fail(std::current_exception());
        }
        if (const auto error = request.find("error"); error != request.end()) {
          fail(std::make_exception_ptr(std::runtime_error("rank " + std::to_string(message->from) +
                                                          ": " + error->get<std::string>())));
        }
        cell = next();
      }
      world_.send(message->from, json{{"slot", request.at("slot")}, {"cell", cell}}.dump());
    }
    for (auto& t : pool) t.join();
    if (failure_) std::rethrow_exception(failure_);
    return shares_;
  }

 private:
  /// Under the lock: the next cell, or -1 once the queue is empty or a failure stopped it.
  int next() {
    if (failure_ || queue_.empty()) return -1;
    const int cell = queue_.front();
    queue_.pop_front();
    return cell;
  }

  /// Under the lock: a finished line onto the file, then to the study.
  void keep(int rank, const json& line) {
    store_.append(line);
    if (finished_) finished_(cell_index(line), line);
    RankShare& share = shares_[static_cast<std::size_t>(rank)];
    ++share.cells;
    share.last_finished_s = world_.seconds();
  }

  /// Under the lock: the first failure is the one rethrown.
  void fail(std::exception_ptr failure) {
    if (!failure_) failure_ = std::move(failure);
  }

  void measure_here() {
    while (true) {
      int cell = -1;
      {
        const std::lock_guard lock(mutex_);
        cell = next();
      }
      if (cell < 0) return;
      try {
        json line = measure_(cell);
        line["provenance"] = cell_provenance(0, world_.size(), threads_);
        const std::lock_guard lock(mutex_);
        keep(0, line);
      } catch (...) {
        const std::lock_guard lock(mutex_);
        fail(std::current_exception());
        return;
      }
    }
  }

  const mpi::World& world_;
  const CellStore& store_;
  std::deque<int> queue_;
  int threads_;
  const std::function<json(int)>& measure_;
  const std::function<void(int, const json&)>& finished_;
  std::vector<RankShare> shares_;
  std::mutex mutex_;
  std::exception_ptr failure_;
};

/// A rank other than 0: its threads ask for cells through its calling thread, the only one that
/// talks to rank 0 (MPI_THREAD_FUNNELED).
class Worker {
 public:
  Worker(const mpi::World& world, int threads, const std::function<json(int)>& measure)
      : world_(world),
        threads_(threads),
        measure_(measure),
        replies_(static_cast<std::size_t>(threads)),
        live_(threads) {}

  void run() {
    std::vector<std::thread> pool;
    for (int slot = 0; slot < threads_; ++slot) pool.emplace_back([this, slot] { measure(slot); });
    while (true) {
      std::deque<json> outgoing;
      bool done = false;
      {
        const std::lock_guard lock(mutex_);
        outgoing.swap(outbox_);
        done = live_ == 0;
      }
      for (const json& request : outgoing) world_.send(0, request.dump());
      if (done && outgoing.empty()) break;
      if (const std::optional<mpi::Message> message = world_.poll()) {
        const json reply = json::parse(message->text);
        {
          const std::lock_guard lock(mutex_);
          replies_[reply.at("slot").get<std::size_t>()] = reply.at("cell").get<int>();
        }
        arrived_.notify_all();
      } else if (outgoing.empty()) {
        std::this_thread::sleep_for(kPollPause);
      }
    }
    for (auto& t : pool) t.join();
    world_.send(0, json{{"bye", true}}.dump());
  }

 private:
  void measure(int slot) {
    json request = {{"slot", slot}, {"line", nullptr}};
    while (true) {
      std::unique_lock lock(mutex_);
      outbox_.push_back(std::move(request));
      std::optional<int>& reply = replies_[static_cast<std::size_t>(slot)];
      arrived_.wait(lock, [&] { return reply.has_value(); });
      const int cell = *reply;
      reply.reset();
      if (cell < 0) break;
      lock.unlock();
      try {
        json line = measure_(cell);
        line["provenance"] = cell_provenance(world_.rank(), world_.size(), threads_);
        request = {{"slot", slot}, {"line", std::move(line)}};
      } catch (const std::exception& e) {
        request = {{"slot", slot}, {"line", nullptr}, {"error", e.what()}};
      }
    }
    --live_;  // under the lock: the loop broke holding it
  }

  const mpi::World& world_;
  int threads_;
  const std::function<json(int)>& measure_;
  std::vector<std::optional<int>> replies_;
  std::deque<json> outbox_;
  int live_;
  std::mutex mutex_;
  std::condition_variable arrived_;
};

}  // namespace

std::vector<RankShare> measure_cells_mpi(const mpi::World& world, const CellStore& store,
                                         const std::vector<int>& todo,
                                         const std::function<double(int)>& cost, int threads,
                                         const std::function<json(int)>& measure,
                                         const std::function<void(int, const json&)>& finished) {
  if (!world.root()) {
    Worker(world, threads, measure).run();
    return {};
  }
  std::vector<int> order = todo;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cost(a) > cost(b); });
  return HandOut(world, store, std::move(order), threads, measure, finished).run();
}

bool serve_cells(const mpi::World* world, const CellStore& store, int threads,
                 const std::function<nlohmann::json(int)>& measure) {
  if (world == nullptr || world->root()) return false;
  measure_cells_mpi(*world, store, {}, {}, threads, measure, {});
  return true;
}

void dismiss_ranks(const mpi::World& world) {
  const CellStore none("", "", "", 0);
  HandOut(world, none, {}, 0, {}, {}).run();
}

std::string format_rank_shares(const std::vector<RankShare>& shares) {
  std::string text;
  double first = 0.0, last = 0.0;
  bool any = false;
  char part[96];
  for (std::size_t r = 0; r < shares.size(); ++r) {
    std::snprintf(part, sizeof part, "%srank %zu: %d cells, last at %.1f s", r > 0 ? "; " : "", r,
                  shares[r].cells, shares[r].last_finished_s);
    text += part;
    if (shares[r].cells == 0) continue;
    first = any ? std::min(first, shares[r].last_finished_s) : shares[r].last_finished_s;
    last = any ? std::max(last, shares[r].last_finished_s) : shares[r].last_finished_s;
    any = true;
  }
  std::snprintf(part, sizeof part, "; tail %.1f s", last - first);
  return text + part;
}

}  // namespace etdmpc::bench
