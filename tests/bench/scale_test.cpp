// The scaling study: every spec error names its field; a tiny real study gives rows whose counts
// follow from the controllers' definitions (Algorithm 1 solves every agent at every instant,
// Algorithm 2 at most that), whose hop counts equal a breadth-first search done here on the
// generated topology, and which do not depend on the thread count or on the run (same seed).
#include "bench/scale.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <queue>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "problems/scenario_generator.hpp"
#include "tests/scratch_folder_support.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class Scale : public test_support::ScratchFolderTest {
 protected:
  Scale() : ScratchFolderTest("scale") {}

  // Two sizes, 5 s (10 instants), a tiny PSO: the whole study flies in well under a second.
  // knn:3 is capped to knn:2 for N = 3; for N = 5 (a 3 + 2 grid) it leaves a diameter of 2.
  static json tiny() {
    return {{"schema", "etdmpc.scale/1"},
            {"name", "tiny"},
            {"agents", {5, 3}},
            {"formation", "grid"},
            {"topology", "knn:3"},
            {"seed", 7},
            {"duration", 5},
            {"threads", 1},
            {"solver", {{"backend", "pso"}, {"particles", 8}, {"iterations", 5}}},
            {"controllers",
             {{{"label", "distributed"}, {"controller", "distributed"}},
              {{"label", "event"}, {"controller", "event"}, {"max_agents", 1000}},
              {{"label", "central"}, {"controller", "centralized"}, {"max_agents", 3}}}}};
  }

  std::string write(const json& document, const std::string& name = "spec.json") const {
    const std::string path = file(name);
    std::ofstream(path) << document.dump();
    return path;
  }

  // Reads a spec that must be refused; returns the error's path with the file name cut off.
  std::string refused(const json& document, const std::string& expected_in_message = "") {
    const std::string file = write(document);
    try {
      read_scale_spec(file);
    } catch (const InputError& e) {
      EXPECT_EQ(e.path().rfind(file, 0), 0u) << e.what();
      if (!expected_in_message.empty()) {
        EXPECT_NE(std::string(e.what()).find(expected_in_message), std::string::npos) << e.what();
      }
      return e.path().substr(std::min(e.path().size(), file.size() + 1));
    }
    ADD_FAILURE() << "accepted: " << document.dump();
    return "";
  }

  // What must not depend on threads, machine or moment: each row without its timing fields.
  static json deterministic(const json& result) {
    json rows = result.at("rows");
    for (json& row : rows) {
      for (const char* key : kTimingFields) {
        EXPECT_TRUE(row.contains(key)) << key;
        row.erase(key);
      }
    }
    return {{"rows", rows}, {"skipped", result.at("skipped")}, {"spec", result.at("spec")}};
  }
};

TEST_F(Scale, ShippedSpecReads) {
  const ScaleSpec s =
      read_scale_spec(std::string(ETDMPC_SOURCE_DIR) + "/data/studies/scaling.json");
  EXPECT_EQ(s.agents, (std::vector<int>{3, 10, 30, 100, 300, 1000}));
  EXPECT_EQ(s.solver, json({{"backend", "pso"}, {"particles", 160}, {"iterations", 50}}));
  EXPECT_EQ(topology_for(s, 3), "knn:2");
  EXPECT_EQ(topology_for(s, 10), "knn:4");
}

TEST_F(Scale, SpecErrorsNameTheField) {
  json d = tiny();
  d["agentz"] = 1;
  EXPECT_EQ(refused(d, "did you mean \"agents\""), "agentz");

  d = tiny();
  d["agents"] = json::array();
  EXPECT_EQ(refused(d, "non-empty"), "agents");
  d["agents"] = {3, 1};
  EXPECT_EQ(refused(d, "[2, 100000]"), "agents[1]");
  d["agents"] = {3, 5, 3};
  EXPECT_EQ(refused(d, "listed twice"), "agents[2]");
  d["agents"] = {3, 4.5};
  EXPECT_EQ(refused(d), "agents[1]");

  d = tiny();
  d["controllers"][1]["controller"] = "evnt";
  EXPECT_EQ(refused(d, "did you mean \"event\""), "controllers[1].controller");
  d = tiny();
  d["controllers"][2]["label"] = "event";
  EXPECT_EQ(refused(d, "repeated label"), "controllers[2].label");
  d = tiny();
  d["controllers"][0]["max_agent"] = 10;
  EXPECT_EQ(refused(d, "did you mean \"max_agents\""), "controllers[0].max_agent");
  d = tiny();
  d["controllers"][1]["max_agents"] = 1;
  EXPECT_EQ(refused(d), "controllers[1].max_agents");
  d = tiny();
  d["controllers"] = {{{"label", "c"}, {"controller", "centralized"}, {"max_agents", 2}}};
  EXPECT_EQ(refused(d, "nothing would be flown"), "controllers");

  d = tiny();
  d["solver"] = {{"backend", "psoo"}};
  EXPECT_EQ(refused(d, "did you mean \"pso\""), "solver.backend");
  d["solver"] = {{"backend", "pso"}, {"particles", 0}};
  EXPECT_EQ(refused(d).rfind("solver", 0), 0u);

  d = tiny();
  for (const json& bad : {json(5.2), json(0), json(-1), json("5")}) {
    d["duration"] = bad;
    EXPECT_EQ(refused(d), "duration") << bad;
  }
  d = tiny();
  d["threads"] = 0;
  EXPECT_EQ(refused(d), "threads");
  d = tiny();
  d["schema"] = "etdmpc.sweep/1";
  EXPECT_EQ(refused(d), "schema");
  // The generator's own checks, reported at the spec's field.
  d = tiny();
  d["formation"] = "wegde";
  EXPECT_EQ(refused(d, "N = 3"), "formation");
  d = tiny();
  d["topology"] = "knn:x";
  EXPECT_EQ(refused(d), "topology");
}

/// The largest hop count of the generated topology, by a breadth-first search over the
/// document's neighbour lists (ids), independent of mpc::hop_counts.
int diameter_of(const json& document) {
  std::map<int, std::vector<int>> neighbours;
  for (const json& a : document.at("agents")) {
    neighbours[a.at("id").get<int>()] = a.at("neighbors").get<std::vector<int>>();
  }
  int worst = 0;
  for (const auto& [source, unused] : neighbours) {
    std::map<int, int> hops{{source, 0}};
    std::queue<int> frontier;
    frontier.push(source);
    while (!frontier.empty()) {
      const int a = frontier.front();
      frontier.pop();
      for (int b : neighbours.at(a)) {
        if (hops.emplace(b, hops.at(a) + 1).second) frontier.push(b);
      }
    }
    EXPECT_EQ(hops.size(), neighbours.size()) << "not connected";
    for (const auto& [unused2, h] : hops) worst = std::max(worst, h);
  }
  return worst;
}

TEST_F(Scale, TinyStudyRowsFollowFromTheControllers) {
  const ScaleSpec spec = read_scale_spec(write(tiny()));
  ASSERT_EQ(spec.agents, (std::vector<int>{3, 5}));  // flown in ascending order
  ScaleOptions options;
  options.records = (dir_ / "records").string();
  const json result = run_scale(spec, options);
  EXPECT_EQ(result.at("schema"), "etdmpc.scale-result/2");
  const json& rows = result.at("rows");
  ASSERT_EQ(rows.size(), 5u);  // N = 3: distributed, event, central; N = 5: distributed, event
  const int instants = 10;     // 5 s / 0.5 s
  std::map<std::pair<int, std::string>, json> by;
  for (const json& row : rows) by[{row.at("agents").get<int>(), row.at("label")}] = row;

  for (int n : {3, 5}) {
    const json& dist = by.at({n, "distributed"});
    const json& event = by.at({n, "event"});
    EXPECT_EQ(dist.at("instants"), instants);
    // Algorithm 1: every agent solves at every instant.
    EXPECT_EQ(dist.at("solves_total").get<std::int64_t>(), n * instants);
    EXPECT_EQ(dist.at("problem_solves").get<std::int64_t>(), n * instants);
    // Algorithm 2: the t_0 solve and then only when a condition fires.
    EXPECT_LE(event.at("solves_total").get<std::int64_t>(), n * instants);
    EXPECT_GE(event.at("solves_total").get<std::int64_t>(), n);
    // The topology actually flown, and its diameter by a search done here.
    problems::GeneratorOptions g;
    g.agents = n;
    g.formation = "grid";
    g.topology = n == 3 ? "knn:2" : "knn:3";
    g.seed = 7;
    const json document = problems::generate_scenario(g);
    std::size_t links = 0;
    for (const json& a : document.at("agents")) links += a.at("neighbors").size();
    for (const json* row : {&dist, &event}) {
      EXPECT_EQ(row->at("topology"), g.topology);
      EXPECT_EQ(row->at("max_hops").get<int>(), diameter_of(document));
      EXPECT_EQ(row->at("edges").get<std::size_t>(), links / 2);
      // Solves times the PSO's M x NIT (no solve fails on these problems).
      EXPECT_EQ(row->at("evaluations").get<std::int64_t>(),
                row->at("solves_total").get<std::int64_t>() * 8 * 5);
      EXPECT_EQ(row->at("failed_solves"), 0);
      // The per-agent times are the wall time spread over agents and instants.
      const double wall = row->at("wall_seconds");
      EXPECT_NEAR(row->at("per_agent_instant_wall_us").get<double>() * n * instants, wall * 1e6,
                  1e-6 * wall * 1e6);
      EXPECT_EQ(row->at("faster_than_real_time").get<bool>(), wall < 5.0);
      // The record written beside it says the same.
      const json record = read_json_file(row->at("record"));
      EXPECT_EQ(record.at("schema"), "etdmpc.run/2");
      EXPECT_EQ(record.at("controller"), row->at("controller"));
      std::int64_t solves = 0;
      for (const json& s : record.at("summary").at("solves")) solves += s.get<std::int64_t>();
      EXPECT_EQ(solves, row->at("solves_total").get<std::int64_t>());
    }
    // One message per agent and neighbour at every instant but the last (docs/concepts.md,
    // "Run records").
    EXPECT_EQ(dist.at("messages").get<std::int64_t>(),
              static_cast<std::int64_t>(links) * (instants - 1));
  }
  EXPECT_EQ(diameter_of(problems::generate_scenario({5, "grid", "knn:3", 0, 7})), 2);

  // The centralized controller: one Problem 1 per instant at N = 3, skipped at N = 5.
  const json& central = by.at({3, "central"});
  EXPECT_EQ(central.at("problem_solves"), instants);
  EXPECT_EQ(central.at("messages"), 0);
  EXPECT_EQ(central.at("threads_used"), 1);
  EXPECT_FALSE(by.count({5, "central"}));
  ASSERT_EQ(result.at("skipped").size(), 1u);
  EXPECT_EQ(result.at("skipped")[0].at("agents"), 5);
  EXPECT_EQ(result.at("skipped")[0].at("label"), "central");
  EXPECT_NE(result.at("skipped")[0].at("reason").get<std::string>().find("max_agents = 3"),
            std::string::npos);
  EXPECT_NE(format_scale_table(result).find("| 5 | event | knn:3 | 2 |"), std::string::npos)
      << format_scale_table(result);
}

TEST_F(Scale, RowsAreTheSameForAnyThreadCountAndRun) {
  const ScaleSpec spec = read_scale_spec(write(tiny()));
  ScaleOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const json a = run_scale(spec, one);
  const json b = run_scale(spec, two);
  const json c = run_scale(spec, one);
  EXPECT_EQ(a.at("threads"), 1);
  EXPECT_EQ(b.at("threads"), 2);
  EXPECT_EQ(deterministic(a), deterministic(b));
  EXPECT_EQ(deterministic(a), deterministic(c));
  // And the seed matters (so the comparison above is not vacuous).
  json other = tiny();
  other["seed"] = 8;
  EXPECT_NE(deterministic(run_scale(read_scale_spec(write(other, "other.json")), one)),
            deterministic(a));
}

TEST_F(Scale, MaxAgentsSkipsTheLargerRows) {
  const ScaleSpec spec = read_scale_spec(write(tiny()));
  ScaleOptions options;
  options.max_agents = 4;
  const json result = run_scale(spec, options);
  for (const json& row : result.at("rows")) EXPECT_EQ(row.at("agents"), 3);
  EXPECT_EQ(result.at("rows").size(), 3u);
  EXPECT_EQ(result.at("skipped").size(), 3u);  // N = 5: distributed, event (--max-agents), central
  EXPECT_EQ(result.at("max_agents"), 4);
  options.max_agents = 2;
  try {
    run_scale(spec, options);
    ADD_FAILURE() << "--max-agents below every N accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "--max-agents");
  }
}

}  // namespace
}  // namespace etdmpc::bench
