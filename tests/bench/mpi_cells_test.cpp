// What an MPI study reports of its ranks (bench/mpi_cells.hpp); the hand-out itself runs under
// mpirun in tests/apps/mpi_test.sh.
#include "bench/mpi_cells.hpp"

#include <gtest/gtest.h>

namespace etdmpc::bench {
namespace {

TEST(RankShares, TheTailIsTheLastRankToFinishMinusTheFirst) {
  EXPECT_EQ(format_rank_shares({{3, 10.0}, {2, 12.5}, {4, 11.0}}),
            "rank 0: 3 cells, last at 10.0 s; rank 1: 2 cells, last at 12.5 s; "
            "rank 2: 4 cells, last at 11.0 s; tail 2.5 s");
}

TEST(RankShares, ARankThatRanNoCellHasNoFinishInTheTail) {
  EXPECT_EQ(format_rank_shares({{5, 20.0}, {0, 0.0}}),
            "rank 0: 5 cells, last at 20.0 s; rank 1: 0 cells, last at 0.0 s; tail 0.0 s");
}

}  // namespace
}  // namespace etdmpc::bench
