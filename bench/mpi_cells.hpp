#pragma once
// A study's cells measured by the ranks of an MPI run (`--mpi`, docs/cluster.md): rank 0 hands
// them out one at a time, largest expected first, and is the only rank that writes the cells
// file. Each finished line travels to rank 0, which appends it (CellStore::append: one write and
// an fsync) before the next cell goes to that thread. So the cells file is the one a single
// process writes, resumed, merged and summarised by the same code, and a shared file system sees
// one writer. Handing out one cell at a time, largest first, is what makes the ranks finish close
// together: a cell takes from a second to a minute, and a static split (`--shard i/K`) leaves the
// ranks that drew the large ones running long after the others are done.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/cell_store.hpp"
#include "common/mpi_world.hpp"

namespace etdmpc::bench {

/// What one rank did: cells measured, and when (mpi::World::seconds) its last one finished.
struct RankShare {
  int cells = 0;
  double last_finished_s = 0.0;
};

/// A study's MPI options: with a world, its cells are measured by measure_cells_mpi.
struct Ranks {
  const mpi::World* world = nullptr;
  /// On rank 0, once every rank is done: what each did (for the command's closing line).
  std::function<void(const std::vector<RankShare>&)> done;
};

/// measure_cells over the ranks of `world`, `threads` threads on each (rank 0's threads measure
/// too; its calling thread hands out the cells and writes the lines). Every rank calls it with the
/// same spec; only rank 0's `store`, `todo` and `finished` are used. Cells go out in the order of
/// decreasing `cost` (an estimate of a cell's time; equal costs in the order of `todo`). Each
/// finished line carries its cell_provenance (bench/machine_info.hpp). A failure on any rank stops
/// the hand-out; the cells in flight on the other threads are finished and kept, and rank 0 then
/// throws the first failure. Returns, on rank 0, each rank's share (empty elsewhere).
std::vector<RankShare> measure_cells_mpi(
    const mpi::World& world, const CellStore& store, const std::vector<int>& todo,
    const std::function<double(int)>& cost, int threads,
    const std::function<nlohmann::json(int)>& measure,
    const std::function<void(int cell, const nlohmann::json& line)>& finished);

/// On rank 0, when it cannot start the hand-out (the cells file it alone reads is refused): every
/// other rank's call of measure_cells_mpi is answered "no cells", so that they end, not wait.
void dismiss_ranks(const mpi::World& world);

/// A study's first step on every rank. On a rank other than 0: measures the cells rank 0 hands
/// out and returns true (rank 0 reads and writes the cells file; this rank has nothing more to
/// do). Without MPI, or on rank 0: returns false at once.
bool serve_cells(const mpi::World* world, const CellStore& store, int threads,
                 const std::function<nlohmann::json(int)>& measure);

/// read() on rank 0 (or without MPI). If it throws (a refused cells file), the other ranks are
/// dismissed first, so that they end rather than wait for cells.
template <typename Read>
std::vector<nlohmann::json> read_or_dismiss(const mpi::World* world, Read&& read) {
  try {
    return read();
  } catch (...) {
    if (world != nullptr) dismiss_ranks(*world);
    throw;
  }
}

/// "rank 0: 12 cells, last at 30.1 s; rank 1: ...; tail 0.9 s": the shares, for the command's
/// closing line (the tail is the last rank's last finish minus the first rank's).
std::string format_rank_shares(const std::vector<RankShare>& shares);

}  // namespace etdmpc::bench
