#pragma once
// The ranks of a run started by mpirun or srun with `--mpi` (docs/cluster.md). MPI is optional at
// build time: without it (ETDMPC_WITH_MPI off, or libopenmpi-dev not found) the class still
// exists, and constructing it throws the one-line error that names the packages to install.
// Only the thread that constructed the world calls MPI (MPI_THREAD_FUNNELED): the threads that
// measure cells or solve agents never touch it, which every MPI library supports.
// Waiting is done by polling and sleeping, never in a blocking MPI call: OpenMPI's blocking
// receive spins a core at 100 %, and on a machine where ranks share cores with the threads that
// compute, a spinning waiter would take a core from them.
#include <optional>
#include <string>

namespace etdmpc::mpi {

/// Whether this build has MPI (the `--mpi` paths work).
bool built();

/// True in a process of a world whose rank is not 0: its errors are rank 0's errors too (every
/// rank reads the same input), so the program prints them only once, from rank 0.
bool quiet_rank();

struct Message {
  int from = 0;
  std::string text;
};

class World {
 public:
  /// Joins the world (MPI_Init_thread). Throws InputError at "--mpi" when the build has no MPI,
  /// when this process was not started by mpirun or srun, or when a world exists already.
  World();
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  /// Sends `text` to rank `to` (returns once the text may be reused; small texts do not wait for
  /// the receiver).
  void send(int to, const std::string& text) const;
  /// The next message that has arrived from any rank, or nothing.
  std::optional<Message> poll() const;
  /// Waits for the next message from any rank, sleeping between polls.
  Message receive() const;
  /// The time since the world was joined, for the ranks' timings.
  double seconds() const;

 private:
  int rank_ = 0;
  int size_ = 1;
  double started_ = 0.0;
};

}  // namespace etdmpc::mpi
