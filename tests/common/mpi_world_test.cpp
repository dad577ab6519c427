// `--mpi` outside a launcher is bad use, refused before MPI is touched: with MPI built, it says
// to start the program with mpirun or srun; without, which packages to install.
#include "common/mpi_world.hpp"

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "common/input_error.hpp"

namespace etdmpc::mpi {
namespace {

TEST(MpiWorld, OutsideALauncherItIsOneErrorAtTheFlag) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    unsetenv(name);
  }
  try {
    const World world;
    FAIL() << "a world without a launcher";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "--mpi");
    const std::string expected = built() ? "not started by mpirun or srun" : "libopenmpi-dev";
    EXPECT_NE(e.reason().find(expected), std::string::npos) << e.reason();
  }
  EXPECT_FALSE(quiet_rank());
}

}  // namespace
}  // namespace etdmpc::mpi
