// The formation suite (`etdmpc suite`): the family it enumerates, each cell's line against a
// flight flown directly, resuming, and spec errors that name the field.
#include "bench/suite.hpp"

#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Suite : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("etdmpc-suite-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Two generated 3-UAV formations (line, ring) and Example 1, 4 s flights judged from 2 s, a
  // cheap PSO, two configurations, both per-agent controllers.
  static json tiny() {
    return {
        {"name", "tiny"},
        {"scenarios",
         {{{"file", std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json"},
           {"family", "paper"}},
          {{"generate", {{"agents", 3}, {"formation", {"line", "ring"}}, {"topology", "line"}}}}}},
        {"set",
         {{"timing.duration_s", 4},
          {"metrics", {{"steady_after_s", 2}}},
          {"solver", {{"backend", "pso"}, {"particles", 6}, {"iterations", 3}}}}},
        {"configurations",
         {{{"label", "paper"}}, {{"label", "slot"}, {"set", {{"centroid_term", "slot"}}}}}},
        {"controllers", {"distributed", "event"}},
        {"seeds", 1}};
  }
  std::string write(const json& spec, const std::string& name = "spec.json") {
    const std::string file = (dir_ / name).string();
    std::ofstream(file) << spec.dump();
    return file;
  }
  std::string error_path(const json& spec) {
    try {
      read_suite_spec(write(spec));
    } catch (const InputError& e) {
      return e.path();
    }
    return "(no error)";
  }

  fs::path dir_;
};

TEST_F(Suite, CellsAreEveryScenarioConfigurationControllerAndSeed) {
  const SuiteSpec spec = read_suite_spec(write(tiny()));
  ASSERT_EQ(spec.scenarios.size(), 3u);
  EXPECT_EQ(spec.scenarios[0].label, "paper-example-1");
  EXPECT_EQ(spec.scenarios[1].label, "line-3-line-z0-s1");
  EXPECT_EQ(spec.scenarios[2].family, "ring N=3 zones=0");
  EXPECT_EQ(spec.cells.size(), 3u * 2 * 2 * 1);
  EXPECT_EQ(spec.cells[5].scenario, 1);
  EXPECT_EQ(spec.cells[5].configuration, 0);
  EXPECT_EQ(spec.cells[5].controller, "event");
}

TEST_F(Suite, ReferenceAndFrameAxesSkipTheScenariosThatWouldRepeat) {
  json spec = tiny();
  const json axes = {{"agents", 6},
                     {"formation", "hexagon"},
                     {"topology", "ring"},
                     {"zones", {0, 2}},
                     {"zone_placement", {"beside", "on-track"}},
                     {"reference", {"straight", "turning"}},
                     {"offsets_frame", {"world", "path"}}};
  spec["scenarios"] = json::array({json{{"generate", axes}}});
  const SuiteSpec s = read_suite_spec(write(spec));
  // zones 0: one placement; zones 2: two. Straight: one frame; turning: two. (1 + 2) x 3 = 9.
  std::vector<std::string> labels;
  for (const auto& scenario : s.scenarios) labels.push_back(scenario.label);
  EXPECT_EQ(labels,
            (std::vector<std::string>{
                "hexagon-6-ring-z0-s1", "hexagon-6-ring-z0-turning-s1",
                "hexagon-6-ring-z0-turning-path-s1", "hexagon-6-ring-z2-beside-s1",
                "hexagon-6-ring-z2-beside-turning-s1", "hexagon-6-ring-z2-beside-turning-path-s1",
                "hexagon-6-ring-z2-on-track-s1", "hexagon-6-ring-z2-on-track-turning-s1",
                "hexagon-6-ring-z2-on-track-turning-path-s1"}));
  EXPECT_EQ(s.scenarios[5].family, "hexagon N=6 zones=2 beside turning path");
  EXPECT_EQ(s.scenarios[5].document.at("offsets_frame"), "path");
  EXPECT_EQ(s.scenarios[5].document.at("reference").at("type"), "arcs");
  spec["scenarios"][0]["generate"]["offsets_frame"] = "body";
  EXPECT_EQ(error_path(spec),
            (dir_ / "spec.json").string() + ".scenarios[0].generate.offsets_frame");
}

TEST_F(Suite, ALineIsWhatTheRunSummaryOfTheSameFlightSays) {
  const SuiteSpec spec = read_suite_spec(write(tiny()));
  const SuiteCell& cell = spec.cells[11];  // scenario 2 (ring), slot, event
  const json line = measure_suite_cell(spec, cell);
  EXPECT_EQ(line.at("scenario"), "ring-3-line-z0-s1");
  EXPECT_EQ(line.at("configuration"), "slot");
  // The same flight, flown directly.
  json document = spec.scenarios[2].document;
  apply_override(document, "centroid_term=slot");
  document["controller"] = "event";
  const problems::Scenario scenario = problems::scenario_from_json(document);
  const mpc::RunSummary s = mpc::fly(scenario, mpc::closed_loop_options(scenario)).summary;
  const json& r = line.at("result");
  EXPECT_EQ(r.at("centroid_error_m"), s.to_json().at("centroid_error_m"));
  EXPECT_EQ(r.at("solves"), s.total_solves());
  EXPECT_DOUBLE_EQ(r.at("solve_fraction").get<double>(),
                   static_cast<double>(s.total_solves()) / (3 * 8));
  EXPECT_EQ(r.at("settle_time_s").is_null(), !s.settle_time_s.has_value());
}

TEST_F(Suite, VaryExpandsAConfigurationPerValueAndConfigurationsMayNameTheirControllers) {
  json spec = tiny();
  spec["configurations"] = {
      {{"label", "E4"},
       {"set", {{"trigger", {{"policy", "event"}, {"conditions", {"E4", "E6"}}, {"eps_o", 20}}}}},
       {"vary", {{"trigger.eps_o", {10, 40}}}},
       {"controllers", {"event"}}},
      {{"label", "time-triggered"}, {"controllers", {"distributed"}}}};
  const SuiteSpec s = read_suite_spec(write(spec));
  ASSERT_EQ(s.configurations.size(), 3u);
  EXPECT_EQ(s.configurations[0].label, "E4 [eps_o=10]");
  EXPECT_EQ(s.configurations[1].label, "E4 [eps_o=40]");
  EXPECT_EQ(s.configurations[1].group, "E4");
  // Scenarios x (2 event configurations + 1 distributed) x 1 seed: the spec's two controllers
  // are replaced, not added to.
  EXPECT_EQ(s.cells.size(), 3u * 3);
  EXPECT_EQ(s.cells[2].controller, "distributed");
  // The varied value is what flies, and the line says which it was.
  const json line = measure_suite_cell(s, s.cells[1]);
  EXPECT_EQ(line.at("configuration_group"), "E4");
  EXPECT_EQ(line.at("varied"), json({{"trigger.eps_o", 40}}));
  json document = s.scenarios[0].document;
  document["trigger"] = {{"policy", "event"}, {"conditions", {"E4", "E6"}}, {"eps_o", 40}};
  document["controller"] = "event";
  const problems::Scenario scenario = problems::scenario_from_json(document);
  EXPECT_EQ(line.at("result").at("solves"),
            mpc::fly(scenario, mpc::closed_loop_options(scenario)).summary.total_solves());
  // Lists of different lengths, and a label that an expansion repeats, are refused.
  const std::string file = (dir_ / "spec.json").string();
  spec["configurations"][0]["vary"]["trigger.eps_p"] = {1, 2, 3};
  EXPECT_EQ(error_path(spec), file + ".configurations[0].vary.trigger.eps_p");
  spec["configurations"][0]["vary"] = {{"trigger.eps_o", {10, 10}}};
  EXPECT_EQ(error_path(spec), file + ".configurations[0].label");
}

TEST_F(Suite, ResumesAndSummarisesByFamily) {
  const SuiteSpec spec = read_suite_spec(write(tiny()));
  const std::string out = (dir_ / "cells.jsonl").string();
  SuiteOptions first;
  first.stop_after = 5;
  EXPECT_EQ(run_suite(spec, out, first).size(), 5u);
  SuiteOptions rest;
  rest.threads = 2;
  const auto lines = run_suite(spec, out, rest);
  EXPECT_EQ(lines.size(), spec.cells.size());
  const json summary = suite_summary(spec, lines);
  EXPECT_TRUE(summary.at("missing_cells").empty());
  ASSERT_EQ(summary.at("families").size(), 3u);
  for (const json& row : summary.at("overall")) {
    EXPECT_EQ(row.at("runs"), 3);
    if (row.at("configuration").get<std::string>().find("distributed") != std::string::npos) {
      EXPECT_EQ(row.at("median_solve_fraction"), 1.0);  // time-triggered: every instant
    }
  }
  // A third run has nothing left to do and changes nothing.
  const auto again = run_suite(spec, out, {});
  EXPECT_EQ(again.size(), lines.size());
}

TEST_F(Suite, EveryShippedSuiteSpecReads) {
  // The specs in data/studies are what users run: each must read (every scenario generated or
  // read and checked under every configuration and controller) and enumerate its cells.
  const std::map<std::string, std::size_t> cells = {
      {"zone-detour", 576},     {"trigger-study", 840}, {"trigger-scale", 40},
      {"trigger-family", 1056}, {"robustness", 1800},   {"robustness-family", 288},
      {"communication", 510},   {"on-route-held-out", 434}};
  int suites = 0;
  for (const auto& entry :
       fs::directory_iterator(std::string(ETDMPC_SOURCE_DIR) + "/data/studies")) {
    if (!entry.is_regular_file()) continue;  // large/: checked below
    if (read_json_file(entry.path().string()).value("schema", "") != "etdmpc.suite/1") continue;
    SCOPED_TRACE(entry.path().string());
    const SuiteSpec spec = read_suite_spec(entry.path().string());
    EXPECT_FALSE(spec.cells.empty());
    if (const auto it = cells.find(spec.name); it != cells.end()) {
      EXPECT_EQ(spec.cells.size(), it->second);
    }
    ++suites;
  }
  EXPECT_GE(suites, 6);
}

TEST_F(Suite, TheFullOnRouteSuiteIsTheHeldOutSliceWithMoreSizesAndSeeds) {
  // data/studies/large/on-route-full.json expands to 2882 cells, which takes a minute to read
  // (every scenario generated and its passage plan worked out): too long for this test suite.
  // It is the held-out slice, read in full above, with N = 100 and seeds 1-10 added: checked
  // here field by field, so that what the slice's read proves holds for it.
  const std::string studies = std::string(ETDMPC_SOURCE_DIR) + "/data/studies/";
  const json held_out = read_json_file(studies + "on-route-held-out.json");
  json full = read_json_file(studies + "large/on-route-full.json");
  json& generate = full["scenarios"][0]["generate"];
  EXPECT_EQ(generate["agents"], json({6, 10, 30, 100}));
  EXPECT_EQ(generate["seed"], json({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  // Flown longer: the 100-ring's last slot leaves its last zone at up to 316 s.
  EXPECT_EQ(full["set"]["timing.duration_s"], 360);
  full["set"]["timing.duration_s"] = 200;
  generate["agents"] = {6, 10, 30};
  generate["seed"] = {3, 4};
  full["scenarios"][1]["file"] = "../scenarios/paper-example-3.json";
  for (const char* key : {"scenarios", "set", "controllers", "seeds", "settle_by_s"}) {
    EXPECT_EQ(full[key], held_out[key]) << key;
  }
  EXPECT_EQ(full["schema"], held_out["schema"]);
}

TEST_F(Suite, SpecErrorsNameTheField) {
  const std::string file = (dir_ / "spec.json").string();
  json spec = tiny();
  spec["controllers"] = {"distributd"};
  EXPECT_EQ(error_path(spec), file + ".controllers[0]");
  spec = tiny();
  spec["configurations"] = json::array();
  EXPECT_EQ(error_path(spec), file + ".configurations");
  spec = tiny();
  spec["scenarios"][1]["generate"]["formation"] = {"ring", "ring"};
  EXPECT_EQ(error_path(spec), file + ".scenarios[1].generate.formation[1]");
  spec = tiny();
  spec["scenarios"][1]["generate"]["formation"] = "star";
  EXPECT_EQ(error_path(spec), file + ".scenarios[1].generate.formation");
  spec = tiny();
  spec["configurations"][1]["set"] = {{"weights.alpah", 1}};  // the scenario refuses it
  EXPECT_EQ(error_path(spec), file + ".scenarios");
  spec = tiny();
  spec["settle_by_s"] = 0;
  EXPECT_EQ(error_path(spec), file + ".settle_by_s");
}

}  // namespace
}  // namespace etdmpc::bench
