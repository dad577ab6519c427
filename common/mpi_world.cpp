#include "common/mpi_world.hpp"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "common/input_error.hpp"

#if ETDMPC_WITH_MPI
#include <mpi.h>
#endif

namespace etdmpc::mpi {
namespace {

std::atomic<bool> quiet{false};

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

#if ETDMPC_WITH_MPI

namespace {

std::atomic<bool> joined{false};

/// Whether a launcher started this process as one rank of a world: OpenMPI's mpirun, MPICH's
/// and Intel's hydra (PMI), and Slurm's srun (PMI-2 or PMIx). Without one, MPI_Init would make a
/// world of one process, and `--mpi` would quietly run everything on one core.
bool started_by_launcher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

}  // namespace

bool built() { return true; }

World::World() {
  if (!started_by_launcher()) {
    throw InputError("--mpi",
                     "this process was not started by mpirun or srun; run e.g. `mpirun -n 4 "
                     "etdmpc ... --mpi` (docs/cluster.md), or leave out --mpi");
  }
  if (joined.exchange(true)) throw std::logic_error("mpi::World: a world exists already");
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw InputError("--mpi",
                     "this MPI library does not let threads run beside MPI "
                     "(MPI_THREAD_FUNNELED); use OpenMPI 4 or MPICH");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  quiet = rank_ != 0;
  started_ = now_seconds();
}

World::~World() { MPI_Finalize(); }

void World::send(int to, const std::string& text) const {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, 0, MPI_COMM_WORLD);
}

std::optional<Message> World::poll() const {
  int arrived = 0;
  MPI_Status status;
  MPI_Iprobe(MPI_ANY_SOURCE, 0, MPI_COMM_WORLD, &arrived, &status);
  if (arrived == 0) return std::nullopt;
  int length = 0;
  MPI_Get_count(&status, MPI_CHAR, &length);
  Message message;
  message.from = status.MPI_SOURCE;
  message.text.resize(static_cast<std::size_t>(length));
  MPI_Recv(message.text.data(), length, MPI_CHAR, status.MPI_SOURCE, 0, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return message;
}

#else

bool built() { return false; }

World::World() {
  throw InputError("--mpi",
                   "this etdmpc was built without MPI; install Debian's libopenmpi-dev and "
                   "openmpi-bin (scripts/bootstrap does), then configure and build again");
}

World::~World() = default;

void World::send(int, const std::string&) const {}

std::optional<Message> World::poll() const { return std::nullopt; }

#endif

bool quiet_rank() { return quiet; }

Message World::receive() const {
  while (true) {
    if (auto message = poll()) return std::move(*message);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

double World::seconds() const { return now_seconds() - started_; }

}  // namespace etdmpc::mpi
