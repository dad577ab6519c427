// The PSO compromise sweep: resumable (a killed run, rerun, ends with exactly the cells of an
// uninterrupted run), shardable (K shards cover every cell once), merge refuses mismatches.
#include "bench/sweep.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "bench/sweep_summary.hpp"
#include "common/input_error.hpp"
#include "problems/fhocp_file.hpp"
#include "tests/scratch_folder_support.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Sweep : public test_support::ScratchFolderTest {
 protected:
  Sweep() : ScratchFolderTest("sweep") {}
  void SetUp() override {
    ScratchFolderTest::SetUp();
    fs::create_directories(dir_ / "fhocp");
    const auto files = problems::fhocp_files_in(std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp");
    fs::copy_file(files.front(), dir_ / "fhocp" / fs::path(files.front()).filename());
  }

  // 2 x 3 cells, one problem, two seeds, a 2 s closed loop: quick, and every part exercised.
  SweepSpec spec(int first_particles = 4) {
    const json document = {
        {"name", "tiny"},
        {"problems", "fhocp"},
        {"grid", {{"particles", {first_particles, 6}}, {"iterations", {2, 3, 4}}}},
        {"seeds", 2},
        {"closed_loop",
         {{"scenario", std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json"},
          {"set", {{"timing.duration_s", 2}, {"metrics", {{"steady_after_s", 1}}}}}}}};
    const std::string path = file("spec-" + std::to_string(first_particles) + ".json");
    std::ofstream(path) << document.dump();
    return read_sweep_spec(path);
  }

  // What must not depend on interruptions, shards or timing: everything but the seconds.
  static json deterministic(const json& line) {
    json l = line;
    l.erase("wall_seconds");
    l["library"].erase("median_seconds");
    l["library"].erase("p95_seconds");
    l["closed_loop"].erase("median_solver_seconds");
    return l;
  }
  static std::map<int, json> by_cell(const std::vector<json>& lines) {
    std::map<int, json> m;
    for (const json& l : lines) EXPECT_TRUE(m.emplace(l.at("cell"), deterministic(l)).second);
    return m;
  }
};

TEST_F(Sweep, AClosedLoopThatEndsBeforeItsSteadyWindowIsRefused) {
  // Its steady errors could never be judged against the thresholds: refused before any cell.
  const json document = {
      {"name", "short"},
      {"grid", {{"particles", {4}}, {"iterations", {2}}}},
      {"seeds", 1},
      {"closed_loop",
       {{"scenario", std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json"},
        {"set", {{"timing.duration_s", 40}}}}}};  // last instant 39.5 s, window from 40 s
  const std::string file = (dir_ / "short.json").string();
  std::ofstream(file) << document.dump();
  try {
    read_sweep_spec(file);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), file + ".closed_loop.scenario");
    EXPECT_NE(e.reason().find("ends before its steady window"), std::string::npos) << e.reason();
  }
}

TEST_F(Sweep, GridIsTheCartesianProductInAFixedOrder) {
  const SweepSpec s = spec();
  ASSERT_EQ(s.cells.size(), 6u);
  EXPECT_EQ(s.cells[0].particles, 4);
  EXPECT_EQ(s.cells[0].iterations, 2);
  EXPECT_EQ(s.cells[2].iterations, 4);
  EXPECT_EQ(s.cells[3].particles, 6);
  EXPECT_EQ(s.cells[5].evaluations_per_solve(), 24);
}

TEST_F(Sweep, KilledAndRerunEndsWithExactlyTheCellsOfAnUninterruptedRun) {
  const SweepSpec s = spec();
  const auto whole = run_sweep(s, file("whole.jsonl"), {});
  ASSERT_EQ(whole.size(), 6u);

  SweepOptions first;
  first.stop_after = 2;  // as if killed after two cells...
  run_sweep(s, file("resumed.jsonl"), first);
  std::ofstream(file("resumed.jsonl"), std::ios::app) << R"({"schema":"etdmpc.sweep/1","cel)";
  // ...in the middle of writing the third.
  EXPECT_EQ(read_finished_cells(file("resumed.jsonl"), s, false).size(), 2u);
  const auto resumed = run_sweep(s, file("resumed.jsonl"), {});
  EXPECT_EQ(by_cell(resumed), by_cell(whole));
  // The file itself holds each cell once, every line complete.
  EXPECT_EQ(by_cell(read_finished_cells(file("resumed.jsonl"), s, false)), by_cell(whole));
  // A third run has nothing left to do.
  int calls = 0;
  SweepOptions again;
  again.progress = [&](int, int, double) { ++calls; };
  EXPECT_EQ(run_sweep(s, file("resumed.jsonl"), again).size(), 6u);
  EXPECT_EQ(calls, 0);
}

TEST_F(Sweep, ShardsCoverEveryCellOnceAndMergeToTheWholeRun) {
  const SweepSpec s = spec();
  const auto whole = run_sweep(s, file("whole.jsonl"), {});
  std::vector<std::string> files;
  std::size_t total = 0;
  for (int i = 0; i < 4; ++i) {  // 4 shards of 6 cells: sizes 2, 2, 1, 1
    SweepOptions o;
    o.shard = {i, 4};
    files.push_back(file("shard" + std::to_string(i) + ".jsonl"));
    const auto lines = run_sweep(s, files.back(), o);
    for (const json& l : lines) EXPECT_EQ(l.at("cell").get<int>() % 4, i);
    total += lines.size();
  }
  EXPECT_EQ(total, 6u);
  const auto merged = merge_sweep_files(files);
  EXPECT_EQ(by_cell(merged), by_cell(whole));
  const json summary = sweep_summary_from_lines(merged);
  EXPECT_TRUE(summary.at("missing_cells").empty());
  EXPECT_FALSE(summary.at("pareto_front").empty());
}

TEST_F(Sweep, MergeRefusesOverlapsAndMismatchedSpecs) {
  SweepOptions half;
  half.shard = {0, 2};
  run_sweep(spec(), file("a.jsonl"), half);
  run_sweep(spec(), file("b.jsonl"), half);  // the same shard again: overlapping cells
  try {
    merge_sweep_files({file("a.jsonl"), file("b.jsonl")});
    ADD_FAILURE() << "overlap accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("also in"), std::string::npos) << e.what();
  }
  SweepOptions other;
  other.shard = {1, 2};
  run_sweep(spec(5), file("c.jsonl"), other);  // another grid: another digest
  try {
    merge_sweep_files({file("a.jsonl"), file("c.jsonl")});
    ADD_FAILURE() << "mismatched spec accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("different spec"), std::string::npos) << e.what();
  }
  // Resuming into a file of another spec is refused too, and the file is left alone.
  const auto size = fs::file_size(file("a.jsonl"));
  EXPECT_THROW(run_sweep(spec(5), file("a.jsonl"), {}), InputError);
  EXPECT_EQ(fs::file_size(file("a.jsonl")), size);
}

TEST_F(Sweep, SummaryNamesTheCheapestCellWithinTheTolerance) {
  const SweepSpec s = spec();
  const json summary = sweep_summary(s, run_sweep(s, file("whole.jsonl"), {}));
  // Recompute the rule by hand from the cells: the default measure is the normalised gap.
  ASSERT_TRUE(s.normalised_gap);
  EXPECT_EQ(summary.at("gap"), "normalised");
  json expected = nullptr;
  std::int64_t cheapest = 0;
  for (const json& c : summary.at("cells")) {
    const json& lib = c.at("library");
    // The normalised gap is never below the relative one's share: f_start - f_best <= |f_best|
    // on these problems, so (f - f_best) / (f_start - f_best) >= (f - f_best) / |f_best|.
    EXPECT_GE(lib.at("median_normalised_gap").get<double>(), lib.at("median_gap").get<double>());
    if (lib.at("median_normalised_gap").get<double>() > s.gap_tolerance) continue;
    const json& loop = c.at("closed_loop");
    if (loop.at("median_centroid_error_m").get<double>() > s.centroid_threshold_m ||
        loop.at("median_pairwise_error_m").get<double>() > s.pairwise_threshold_m) {
      continue;
    }
    const std::int64_t e = c.at("evaluations_per_solve");
    if (expected.is_null() || e < cheapest) {
      expected = c.at("cell");
      cheapest = e;
    }
  }
  EXPECT_EQ(summary.at("compromise"), expected);
  EXPECT_NE(format_sweep_summary(summary).find("Compromise"), std::string::npos);
  EXPECT_NE(format_sweep_summary(summary).find("median norm. gap <="), std::string::npos);
}

TEST_F(Sweep, RelativeGapIsTheOldCriterionAndABadMeasureIsNamed) {
  const std::string spec_file = file("relative.json");
  json document = {
      {"name", "rel"}, {"problems", "fhocp"}, {"grid", {{"particles", {4}}, {"iterations", {2}}}},
      {"seeds", 1},    {"gap", "relative"},   {"gap_tolerance", 1.0}};
  std::ofstream(spec_file) << document.dump();
  const SweepSpec s = read_sweep_spec(spec_file);
  EXPECT_FALSE(s.normalised_gap);
  const json summary = sweep_summary(s, run_sweep(s, file("rel.jsonl"), {}));
  EXPECT_EQ(summary.at("gap"), "relative");
  EXPECT_EQ(summary.at("compromise_library_only"), 0);  // any gap is within 1
  document["gap"] = "absolute";
  std::ofstream(spec_file) << document.dump();
  try {
    read_sweep_spec(spec_file);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), spec_file + ".gap");
  }
}

}  // namespace
}  // namespace etdmpc::bench
