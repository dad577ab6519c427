// The PSO compromise sweep: resumable (a killed run, rerun, ends with exactly the cells of an
// uninterrupted run), shardable (K shards cover every cell once), merge refuses mismatches.
#include "bench/sweep.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>

#include <gtest/gtest.h>

#include "bench/sweep_summary.hpp"
#include "common/input_error.hpp"
#include "common/json_reader.hpp"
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
    l.erase("provenance");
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
    const SweepLoop& only = s.closed_loops.loops.at(0);
    if (loop.at("median_centroid_error_m").get<double>() > only.centroid_threshold_m ||
        loop.at("median_pairwise_error_m").get<double>() > only.pairwise_threshold_m) {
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

// A one-object "closed_loop" (the form before loops had names) is read as it always was: the
// digest of the same fields, so its cells files stay valid; its lines and summary without named
// loops; its compromise by the median errors alone.
TEST_F(Sweep, AOneObjectClosedLoopIsReadAndSummarisedAsBefore) {
  const SweepSpec s = spec();
  EXPECT_FALSE(s.closed_loops.named);
  const json document = read_json_file(file("spec-4.json"));
  json canonical = json::object();
  for (const char* key : {"problems", "grid", "seeds", "closed_loop"}) {
    canonical[key] = document.at(key);
  }
  canonical["library_gaps"] = "relative, normalised";
  EXPECT_EQ(s.digest, spec_digest(canonical));
  // The thresholds default to Example 1's trigger thresholds, as before.
  EXPECT_EQ(s.closed_loops.loops.at(0).centroid_threshold_m, 20.0);
  EXPECT_EQ(s.closed_loops.loops.at(0).pairwise_threshold_m, 30.0);
  auto lines = run_sweep(s, file("one.jsonl"), {});
  for (const json& l : lines) {
    EXPECT_FALSE(l.contains("closed_loops"));
    EXPECT_FALSE(l.at("closed_loop").contains("worst_pairwise_error_m"));
  }
  // A file written before the part digests existed (its lines without "parts") is read back.
  std::string old_text;
  for (json l : lines) {
    l["spec"].erase("parts");
    old_text += l.dump() + "\n";
  }
  std::ofstream(file("old.jsonl")) << old_text;
  const auto old_lines = read_finished_cells(file("old.jsonl"), s, false);
  EXPECT_EQ(by_cell(old_lines).size(), 6u);
  const json before = sweep_summary(s, old_lines);
  const json now = sweep_summary(s, lines);
  EXPECT_FALSE(now.contains("loops"));
  for (const char* key : {"compromise", "compromise_library_only", "pareto_front", "thresholds"}) {
    EXPECT_EQ(now.at(key), before.at(key)) << key;
  }
  EXPECT_NE(format_sweep_summary(now).find("closed-loop errors within 20 m / 30 m"),
            std::string::npos);
}

class SweepLoops : public Sweep {
 protected:
  // 2 cells x 2 named loops, two seeds, 2 s flights: "loose" holds anything, "tight" nothing.
  json loops_document(json loops) {
    return {{"name", "two-loops"},
            {"problems", "fhocp"},
            {"grid", {{"particles", {4, 6}}, {"iterations", {2}}}},
            {"seeds", 2},
            {"gap_tolerance", 10.0},
            {"closed_loop", std::move(loops)}};
  }
  static json loop(const std::string& name, double threshold_m, int example = 1) {
    return {{"name", name},
            {"scenario", std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-" +
                             std::to_string(example) + ".json"},
            {"set", {{"timing.duration_s", 2}, {"metrics", {{"steady_after_s", 1}}}}},
            {"thresholds", {{"centroid_m", threshold_m}, {"pairwise_m", threshold_m}}}};
  }
  json two_loops() {
    return loops_document(json::array({loop("loose", 1e6), loop("tight", 1e-3)}));
  }
  SweepSpec read(const json& document, const std::string& name = "loops.json") {
    std::ofstream(file(name)) << document.dump();
    return read_sweep_spec(file(name));
  }
  // The refusal of `document` as a spec: its path, which must name the field.
  std::string refusal(const json& document) {
    try {
      read(document, "bad.json");
    } catch (const InputError& e) {
      return e.path().substr(file("bad.json").size()) + ": " + e.reason();
    }
    return "accepted";
  }
};

TEST_F(SweepLoops, EachLoopNamesItsCompromiseWorkedOutFromItsCells) {
  const SweepSpec s = read(two_loops());
  ASSERT_TRUE(s.closed_loops.named);
  const auto lines = run_sweep(s, file("cells.jsonl"), {});
  const json summary = sweep_summary(s, lines);
  ASSERT_EQ(summary.at("loops").size(), 2u);
  // By hand: "loose" (1e6 m) holds in both cells, so the cheaper (M = 4, 8 evaluations, cell 0)
  // is its compromise if its gap is within 10 (a solve never leaves ten times what it could
  // improve); "tight" (1 mm) holds in neither.
  std::map<int, json> cells;
  for (const json& c : summary.at("cells")) cells[c.at("cell").get<int>()] = c;
  ASSERT_LE(cells.at(0).at("library").at("median_normalised_gap").get<double>(), 10.0);
  EXPECT_EQ(summary.at("loops")[0].at("name"), "loose");
  EXPECT_EQ(summary.at("loops")[0].at("compromise"), 0);
  EXPECT_TRUE(summary.at("loops")[0].at("reason").is_null());
  EXPECT_TRUE(summary.at("loops")[1].at("compromise").is_null());
  EXPECT_TRUE(summary.at("compromise").is_null());  // no one cell holds both
  // The worst over the seeds is never below the median, and is what decides "tight": its
  // reason is the error with the largest ratio to 1 mm in the cell whose largest ratio is least.
  std::string cause;
  int closest = -1;
  double least = 0.0;
  for (const auto& [k, c] : cells) {
    const json& part = c.at("closed_loops")[1];
    EXPECT_EQ(part.at("name"), "tight");
    EXPECT_GE(part.at("worst_pairwise_error_m").get<double>(),
              part.at("median_pairwise_error_m").get<double>());
    EXPECT_GE(part.at("worst_centroid_error_m").get<double>(),
              part.at("median_centroid_error_m").get<double>());
    std::string largest;
    double ratio = -1.0;
    for (const char* e : {"median_centroid_error_m", "median_pairwise_error_m",
                          "worst_centroid_error_m", "worst_pairwise_error_m"}) {
      if (part.at(e).get<double>() / 1e-3 > ratio) {
        ratio = part.at(e).get<double>() / 1e-3;
        largest = e;
      }
    }
    if (closest < 0 || ratio < least) {
      closest = k;
      least = ratio;
      cause = largest;
    }
  }
  const json& reason = summary.at("loops")[1].at("reason");
  EXPECT_EQ(reason.at("closest_cell"), closest);
  EXPECT_EQ(reason.at("cause"), cause);
  EXPECT_TRUE(summary.at("loops")[1].at("compromise_loop_only").is_null());
  // The printed "none" names the loop, the error and the closest cell's numbers.
  const std::string text = format_sweep_summary(summary);
  const std::string error = cause.substr(0, cause.size() - 2);
  std::string spelt = error;
  std::replace(spelt.begin(), spelt.end(), '_', ' ');
  EXPECT_NE(text.find("  tight: none: no cell within the gap tolerance keeps its " + spelt +
                      " within 0.001 m; the closest is M = " +
                      std::to_string(cells.at(closest).at("settings").at("particles").get<int>())),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  loose: M = 4, NIT = 2"), std::string::npos) << text;
  EXPECT_NE(text.find("Every loop at once: none: tight has no compromise"), std::string::npos);
  // Merged shards give the same summary (the spec block carries the loops).
  EXPECT_EQ(sweep_summary_from_lines(lines).at("loops"), summary.at("loops"));
}

TEST_F(SweepLoops, LoopsThatFlyTheSameFlightsReportTheSameNumbers) {
  // Example 2 is Example 1's flight under another trigger: time-triggered, they are one flight.
  json a = loop("tt-1", 1e6, 1), b = loop("tt-2", 1e6, 2);
  a["variant"] = b["variant"] = "time-triggered";
  json document = loops_document(json::array({a, b}));
  document["grid"]["particles"] = {4};
  const SweepSpec s = read(document);
  EXPECT_EQ(flight_key(s.closed_loops.loops[0]), flight_key(s.closed_loops.loops[1]));
  const json line = measure_cell(s, s.cells[0]);
  json one = line.at("closed_loops")[0], two = line.at("closed_loops")[1];
  EXPECT_EQ(one.at("controller"), "distributed");
  EXPECT_EQ(one.at("median_solves"), 3 * 4);  // every UAV at every one of the 4 instants
  EXPECT_EQ(two.at("scenario"), "paper-example-2/time-triggered");
  for (json* part : {&one, &two}) {
    for (const char* label : {"name", "scenario", "median_solver_seconds"}) part->erase(label);
  }
  EXPECT_EQ(one, two);
  // ... and flown independently, the second loop gives the same (the key changes nothing).
  // (json::array: a braced list of one json is that json itself under Clang, an array under GCC)
  const SweepSpec alone = read(loops_document(json::array({b})), "alone.json");
  json solo = measure_cell(alone, alone.cells[0]).at("closed_loops")[0];
  for (const char* label : {"name", "scenario", "median_solver_seconds"}) solo.erase(label);
  EXPECT_EQ(solo, one);
}

TEST_F(SweepLoops, ACellsFileOfAnotherSpecIsRefusedNamingTheChange) {
  const SweepSpec s = read(two_loops());
  SweepOptions one;
  one.stop_after = 1;
  run_sweep(s, file("cells.jsonl"), one);
  const auto refusal = [&](const json& document) {
    try {
      run_sweep(read(document, "changed.json"), file("cells.jsonl"), {});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  json added = two_loops();
  added["closed_loop"].push_back(loop("third", 1.0));
  EXPECT_NE(refusal(added).find("changed: closed_loop ('third' added)"), std::string::npos)
      << refusal(added);
  json grid = two_loops();
  grid["grid"]["iterations"] = {3};
  EXPECT_NE(refusal(grid).find("changed: grid)"), std::string::npos) << refusal(grid);
  json seeds = two_loops();
  seeds["closed_loop"][1]["seeds"] = 1;
  EXPECT_NE(refusal(seeds).find("changed: closed_loop ('tight' changed)"), std::string::npos);
  // The one-object form's file, resumed under the named loops.
  run_sweep(spec(), file("one.jsonl"), one);
  try {
    run_sweep(s, file("one.jsonl"), {});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one.jsonl:1: written by a different spec"),
              std::string::npos);
    EXPECT_NE(std::string(e.what()).find("changed: "), std::string::npos) << e.what();
  }
  // A loop's thresholds judge cells, they do not measure them: the file stays valid.
  json judged = two_loops();
  judged["closed_loop"][1]["thresholds"] = {{"centroid_m", 5}, {"pairwise_m", 5}};
  EXPECT_EQ(run_sweep(read(judged, "judged.json"), file("cells.jsonl"), {}).size(), 2u);
}

TEST_F(SweepLoops, BadLoopFieldsAreRefusedNamingTheField) {
  const auto with = [&](const std::function<void(json&)>& change) {
    json d = two_loops();
    change(d);
    return refusal(d);
  };
  const auto starts = [](const std::string& text, const std::string& prefix) {
    return text.compare(0, prefix.size(), prefix) == 0;
  };
  std::string r = with([](json& d) { d["closed_loop"][0]["scenaro"] = "x.json"; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].scenaro: unknown field")) << r;
  r = with([](json& d) { d["closed_loop"][1]["name"] = "loose"; });
  EXPECT_TRUE(starts(r, ".closed_loop[1].name: \"loose\" names an earlier loop")) << r;
  r = with([](json& d) { d["closed_loop"][0]["controller"] = "centralized"; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].controller: unknown controller \"centralized\"")) << r;
  r = with([](json& d) { d["closed_loop"][0]["variant"] = "centralized"; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].controller: the scenario flies the \"centralized\"")) << r;
  r = with([](json& d) { d["closed_loop"][0].erase("scenario"); });
  EXPECT_TRUE(starts(r, ".closed_loop[0].scenario: ")) << r;
  r = with([](json& d) { d["closed_loop"][0]["scenario"] = "no-such.json"; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].scenario: ")) << r;
  r = with([](json& d) { d["closed_loop"][0]["name"] = 7; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].name: ")) << r;
  r = with([](json& d) { d["closed_loop"][0]["name"] = "two words"; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].name: expected a name")) << r;
  r = with([](json& d) { d["closed_loop"][0]["thresholds"] = "20"; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].thresholds: ")) << r;
  r = with([](json& d) { d["closed_loop"][0]["thresholds"]["pairwise_m"] = -1; });
  EXPECT_TRUE(starts(r, ".closed_loop[0].thresholds.pairwise_m: expected a distance > 0")) << r;
  r = with([](json& d) { d["closed_loop"] = "loops"; });
  EXPECT_TRUE(starts(r, ".closed_loop: expected a list of named loops")) << r;
  r = with([](json& d) { d["closed_loop"] = json::array(); });
  EXPECT_TRUE(starts(r, ".closed_loop: expected 1 to 100 loops")) << r;
  r = with([](json& d) { d["closed_loop"][0].erase("name"); });
  EXPECT_TRUE(starts(r, ".closed_loop[0].name: ")) << r;
  r = with([](json& d) { d["thresholds"] = {{"centroid_m", 20}}; });
  EXPECT_TRUE(starts(r, ".thresholds: named loops carry their own")) << r;
}

}  // namespace
}  // namespace etdmpc::bench
