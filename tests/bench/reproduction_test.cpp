// etdmpc reproduce over several seeds: every run flown per seed, the tables showing the median and
// the range, the summary holding each seed's numbers.
#include "bench/reproduction.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(Reproduction, SeveralSeedsGiveTheMedianAndTheRangeOfEveryCell) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("etdmpc-reproduce-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "scenarios");
  // Example 1, 3 s, a PSO small enough that the seed shows in the solves.
  json scenario =
      read_json_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json");
  apply_override(scenario, "timing.duration_s=3");
  apply_override(scenario, "metrics.steady_after_s=1");
  apply_override(scenario, R"(solver={"backend":"pso","particles":4,"iterations":2})");
  std::ofstream(dir / "scenarios" / "tiny.json") << scenario.dump();
  const json reference = {
      {"tables",
       {{{"id", "table3"},
         {"title", "Tiny"},
         {"scenario", "tiny.json"},
         {"columns", {{{"label", "event"}, {"variant", ""}, {"paper", {9, 9, 9}}}}}}}},
      {"notes", json::array()}};

  ReproductionOptions options;
  options.scenarios_dir = (dir / "scenarios").string();
  options.out_dir = (dir / "out").string();
  options.seeds = {4, 5, 6};
  options.threads = 2;
  const std::vector<ReproductionRun> runs = reproduce_paper(options, reference);
  ASSERT_EQ(runs.size(), 1u);
  const ReproductionRun& run = runs[0];
  ASSERT_EQ(run.summaries.size(), 3u);
  EXPECT_EQ(run.seeds, (std::vector<std::uint64_t>{4, 5, 6}));
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(fs::path(run.record_files[k]).filename(),
              "table3-event-s" + std::to_string(run.seeds[k]) + ".json");
    const json record = read_json_file(run.record_files[k]);
    EXPECT_EQ(record.at("scenario").at("seed"), run.seeds[k]);
  }

  // The cells are "median [min-max]", worked here from each seed's summary: the first UAV's
  // solves (with the paper's number), and the steady centroid error, which the seeds change.
  std::vector<int> solves;
  std::vector<double> centroid;
  for (const auto& s : run.summaries) {
    solves.push_back(s.solves[0]);
    ASSERT_TRUE(s.centroid_error_m.max_steady.has_value());
    centroid.push_back(*s.centroid_error_m.max_steady);
  }
  std::sort(solves.begin(), solves.end());
  std::sort(centroid.begin(), centroid.end());
  ASSERT_LT(centroid[0], centroid[2]) << "the seeds should give different flights";
  const auto one_decimal = [](double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f", x);
    return std::string(text);
  };
  const std::string tables = format_tables(runs, reference);
  const std::string solves_cell = std::to_string(solves[1]) + " [" + std::to_string(solves[0]) +
                                  "-" + std::to_string(solves[2]) + "] (9)";
  const std::string centroid_cell = one_decimal(centroid[1]) + " [" + one_decimal(centroid[0]) +
                                    "-" + one_decimal(centroid[2]) + "]";
  EXPECT_NE(tables.find(solves_cell), std::string::npos) << tables;
  EXPECT_NE(tables.find(centroid_cell), std::string::npos) << tables;

  const json summary = reproduction_summary(runs, reference);
  const json& column = summary["tables"][0]["columns"][0];
  ASSERT_EQ(column["seeds"].size(), 3u);
  EXPECT_EQ(column["seeds"][1]["seed"], 5);
  EXPECT_EQ(column["spread"]["solves"][0]["median"], solves[1]);
  EXPECT_EQ(column["spread"]["centroid_error_m"]["min"], centroid[0]);
  EXPECT_EQ(column["spread"]["centroid_error_m"]["max"], centroid[2]);
  EXPECT_EQ(column["spread"]["centroid_error_m"]["median"], centroid[1]);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace etdmpc::bench
