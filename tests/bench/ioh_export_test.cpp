// The IOHprofiler files and the long CSV of one small hand-made data set, checked line by line
// against the format IOHanalyzer reads (docs/compare-format.md, "IOHprofiler data").
#include "bench/ioh_export.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;

// One backend on one 16-dimensional function: seed 1 improved at evaluations 1 and 40 and ran to
// 400; seed 2 improved once at 400, its last evaluation; seed 3 never found a feasible point.
std::vector<IohAlgorithm> example() {
  IohFunction f{2, "ex1_a1", 16, {}};
  f.runs.push_back({1, 400, {{1, 0.5}, {40, 0.125}}});
  f.runs.push_back({2, 400, {{400, 0.25}}});
  f.runs.push_back({3, 120, {}});
  return {{"pso 40x100 (paper's)", {f}}};
}

TEST(IohExport, InfoFileIsTheThreeLineBlock) {
  const auto a = example();
  EXPECT_EQ(ioh_info_text(a[0], a[0].functions[0], "etdmpc-fhocp"),
            "suite = 'etdmpc-fhocp', funcId = 2, funcName = 'ex1_a1', DIM = 16, "
            "maximization = 'F', algId = 'pso 40x100 (paper\"s)'\n"
            "%\n"
            "data_f2_ex1_a1/IOHprofiler_f2_DIM16.dat, 1:400|+1.25000e-01, 1:400|+2.50000e-01, "
            "1:120|Inf\n");
}

TEST(IohExport, DatFileHasOneBlockPerRunEndingAtTheLastEvaluation) {
  const auto a = example();
  const std::string header = "\"function evaluation\" \"current f(x)\" \"best-so-far f(x)\"\n";
  EXPECT_EQ(ioh_dat_text(a[0].functions[0]),
            header +
                "1 +5.0000000000e-01 +5.0000000000e-01\n"
                "40 +1.2500000000e-01 +1.2500000000e-01\n"
                "400 +1.2500000000e-01 +1.2500000000e-01\n" +  // the run's end, no improvement
                header +
                "400 +2.5000000000e-01 +2.5000000000e-01\n" + header + "120 Inf Inf\n");
}

TEST(IohExport, LongCsvHasOneRowPerDatLine) {
  const std::string csv = ioh_long_csv(example());
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "evaluation,best_so_far,function_id,function_name,algorithm_id,dimension,run_id,"
            "seed\r");
  std::getline(in, line);
  EXPECT_EQ(line, "1,+5.0000000000e-01,2,ex1_a1,pso 40x100 (paper's),16,1,1\r");
  int rows = 1;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 5);  // 3 + 1 + 1
}

TEST(IohExport, FolderIsReplacedWhole) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("etdmpc-ioh-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "stale");
  const auto folders = write_ioh_folder(example(), dir.string(), "etdmpc-fhocp");
  ASSERT_EQ(folders, std::vector<std::string>{"pso_40x100__paper_s_"});
  EXPECT_FALSE(fs::exists(dir / "stale"));
  const fs::path algo = dir / folders[0];
  EXPECT_TRUE(fs::is_regular_file(algo / "IOHprofiler_f2_ex1_a1.info"));
  std::ifstream dat(algo / "data_f2_ex1_a1" / "IOHprofiler_f2_DIM16.dat");
  std::stringstream text;
  text << dat.rdbuf();
  EXPECT_EQ(text.str(), ioh_dat_text(example()[0].functions[0]));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace etdmpc::bench
