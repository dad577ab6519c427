// Scenario files: the paper examples, every class of validation error, the round trip, overrides.
#include "problems/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"

namespace {

using etdmpc::InputError;
using nlohmann::json;
namespace pr = etdmpc::problems;

std::string scenario_path(int example) {
  return std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-" +
         std::to_string(example) + ".json";
}

json example_document(int example) { return etdmpc::read_json_file(scenario_path(example)); }

// The InputError that reading `document` raises (a test failure if none).
InputError error_of(const json& document) {
  try {
    pr::scenario_from_json(document);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for " << document.dump();
  return InputError("", "");
}

// Checks the error's JSON path, that it is one line, and that it contains every word.
void expect_error(const json& document, const std::string& path,
                  std::initializer_list<std::string> words) {
  const InputError e = error_of(document);
  EXPECT_EQ(e.path(), path) << e.what();
  const std::string what = e.what();
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  for (const std::string& w : words) EXPECT_NE(what.find(w), std::string::npos) << what;
}

json with(json document, const std::string& assignment) {
  etdmpc::apply_override(document, assignment);
  return document;
}

void expect_near(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double tolerance = 1e-9) {
  EXPECT_NEAR(a.x(), b.x(), tolerance);
  EXPECT_NEAR(a.y(), b.y(), tolerance);
}

// --- the paper's scenario files --------------------------------------------------------------

TEST(ScenarioPaper, ThePaperFilesPinTheirControllerAUserFileGetsTheSuitesChoice) {
  // The paper's files say "paper" and turn the passage plan and both barriers off, so they fly
  // as the paper does; a file that says none of it gets the slot term, the plan and the barriers.
  for (int example : {1, 2, 3}) {
    const pr::Scenario s = pr::scenario_from_json(example_document(example));
    EXPECT_EQ(s.centroid_term, pr::CentroidTerm::kPaper) << example;
    EXPECT_FALSE(s.passage.enabled) << example;
    EXPECT_EQ(s.passage_plan, nullptr) << example;
    EXPECT_FALSE(s.zone_barrier.enabled) << example;
    EXPECT_FALSE(s.separation.enabled) << example;
  }
  json own = example_document(3);
  own.erase("centroid_term");
  own.erase("passage_plan");
  own.erase("zone_barrier");
  own.erase("separation");
  const pr::Scenario s = pr::scenario_from_json(own);
  EXPECT_TRUE(s.zone_barrier.enabled);
  EXPECT_TRUE(s.separation.enabled);
  EXPECT_EQ(s.separation.min, 100.0);
  EXPECT_EQ(s.centroid_term, pr::CentroidTerm::kSlot);
  EXPECT_TRUE(s.passage.enabled);
  ASSERT_NE(s.passage_plan, nullptr);
  EXPECT_FALSE(s.passage_plan->empty());  // UAV 1's track crosses the zone
  EXPECT_EQ(pr::scenario_from_json(pr::to_json(s)).centroid_term, pr::CentroidTerm::kSlot);
}

TEST(ScenarioPaper, Example1MatchesSectionIVAndTable1) {
  const pr::Scenario s = pr::read_scenario_file(scenario_path(1));
  EXPECT_EQ(s.name, "paper-example-1");
  EXPECT_NE(s.description.find("Table 3"), std::string::npos);
  ASSERT_EQ(s.num_agents(), 3);
  // Table 1's columns are x, y, v, theta: UAV 1 flies at 131 m/s with heading 1.18 rad.
  EXPECT_EQ(s.agents[0].id, 1);
  EXPECT_DOUBLE_EQ(s.agents[0].initial_state.px, -708);
  EXPECT_DOUBLE_EQ(s.agents[0].initial_state.py, -1796);
  EXPECT_DOUBLE_EQ(s.agents[0].initial_state.theta, 1.18);
  EXPECT_DOUBLE_EQ(s.agents[0].initial_state.v, 131);
  EXPECT_DOUBLE_EQ(s.agents[1].initial_state.theta, 0.38);
  EXPECT_DOUBLE_EQ(s.agents[1].initial_state.v, 154);
  EXPECT_DOUBLE_EQ(s.agents[2].initial_state.theta, -0.16);
  EXPECT_DOUBLE_EQ(s.agents[2].initial_state.v, 138);
  // N1 = {2}, N2 = {1, 3}, N3 = {2}, as indices.
  EXPECT_EQ(s.agents[0].neighbors, (std::vector<int>{1}));
  EXPECT_EQ(s.agents[1].neighbors, (std::vector<int>{0, 2}));
  EXPECT_EQ(s.agents[2].neighbors, (std::vector<int>{1}));
  EXPECT_EQ(s.edges(), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
  // p_ij^d = desired p_i - p_j for neighbour j, oriented from each agent's side.
  expect_near(s.agents[0].offsets[0], {1000, -1000});   // p_12
  expect_near(s.agents[1].offsets[0], {-1000, 1000});   // p_21 = -p_12
  expect_near(s.agents[1].offsets[1], {-1000, -1000});  // p_23
  expect_near(s.agents[2].offsets[0], {1000, 1000});    // p_32 = -p_23
  // p_13 is not an edge but is kept (and consistent).
  ASSERT_EQ(s.non_edge_offsets.size(), 1u);
  EXPECT_EQ(s.non_edge_offsets[0].i, 0);
  EXPECT_EQ(s.non_edge_offsets[0].j, 2);
  expect_near(s.non_edge_offsets[0].p_ij, {0, -2000});
  EXPECT_EQ(s.timing.intervals(), 8);
  EXPECT_EQ(s.timing.instants(), 216);
  EXPECT_DOUBLE_EQ(s.timing.substep(), 0.1);
  EXPECT_DOUBLE_EQ(s.limits.a_max, 10);
  EXPECT_DOUBLE_EQ(s.limits.omega_max, 0.15);
  EXPECT_DOUBLE_EQ(s.weights.gamma, 100);
  EXPECT_DOUBLE_EQ(s.weights.mu, 0);
  EXPECT_TRUE(s.zones.empty());
  EXPECT_TRUE(s.reference.is_line());
  expect_near(s.reference.position(10), {500, 0});
  EXPECT_EQ(s.controller, "event");
  EXPECT_EQ(s.trigger["conditions"], json({"E3", "E4", "E6"}));
  EXPECT_EQ(s.trigger["eps_o"], 20);
  EXPECT_EQ(s.trigger["eps_p"], 30);
  EXPECT_EQ(s.solver["particles"], 40);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.variants.size(), 8u);
}

TEST(ScenarioPaper, SlotsReproduceEveryOffsetAndAreCentred) {
  const pr::Scenario s = pr::read_scenario_file(scenario_path(1));
  ASSERT_EQ(s.slots.size(), 3u);
  expect_near(s.slots[0] - s.slots[1], {1000, -1000});
  expect_near(s.slots[1] - s.slots[2], {-1000, -1000});
  expect_near(s.slots[0] - s.slots[2], {0, -2000});
  expect_near(s.slots[0] + s.slots[1] + s.slots[2], {0, 0});
  // UAV 1 flies 1000 m to the right of the centre (y = -1000): the zone of Example 3
  // (docs/design.md) relies on it.
  expect_near(s.slots[0], {1000.0 / 3.0, -1000});
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    for (std::size_t k = 0; k < s.agents[a].neighbors.size(); ++k) {
      expect_near(s.slots[a] - s.slots[s.agents[a].neighbors[k]], s.agents[a].offsets[k]);
    }
  }
}

TEST(ScenarioPaper, Example2UsesE2E5E6) {
  const pr::Scenario s = pr::read_scenario_file(scenario_path(2));
  EXPECT_EQ(s.trigger["conditions"], json({"E2", "E5", "E6"}));
  EXPECT_EQ(s.trigger["delta_k"], 1);
  EXPECT_DOUBLE_EQ(s.trigger["eta"].get<double>(), 1.0);
  EXPECT_EQ(s.timing.instants(), 216);
  EXPECT_TRUE(s.zones.empty());
  const pr::Scenario k3 = pr::scenario_variant(s, "delta-k-3");
  EXPECT_EQ(k3.trigger["delta_k"], 3);
  EXPECT_EQ(k3.trigger["conditions"], json({"E2", "E5", "E6"}));
}

TEST(ScenarioPaper, Example3HasTheZoneAndItsVariant) {
  const pr::Scenario s = pr::read_scenario_file(scenario_path(3));
  ASSERT_EQ(s.zones.size(), 1u);
  expect_near(s.zones[0].center, {7500, -1850});
  EXPECT_DOUBLE_EQ(s.zones[0].radius, 1000);
  EXPECT_DOUBLE_EQ(s.zones[0].d_safe, 1200);
  EXPECT_DOUBLE_EQ(s.weights.mu, 3e10);
  EXPECT_EQ(s.trigger["conditions"], json({"E1", "E2", "E4", "E5", "E6"}));
  EXPECT_EQ(s.trigger["eps_o"], 30);
  EXPECT_EQ(s.trigger["delta_k"], 3);
  const pr::Scenario wide = pr::scenario_variant(s, "d-safe-1800");
  EXPECT_DOUBLE_EQ(wide.zones[0].d_safe, 1800);
  EXPECT_EQ(wide.name, "paper-example-3/d-safe-1800");
  EXPECT_TRUE(wide.variants.empty());
}

TEST(ScenarioPaper, Example1Variants) {
  const pr::Scenario s = pr::read_scenario_file(scenario_path(1));
  const pr::Scenario eps = pr::scenario_variant(s, "eps-40-50");
  EXPECT_EQ(eps.trigger["eps_o"], 40);
  EXPECT_EQ(eps.trigger["eps_p"], 50);
  EXPECT_EQ(eps.trigger["conditions"], json({"E3", "E4", "E6"}));
  const pr::Scenario tt = pr::scenario_variant(s, "time-triggered");
  EXPECT_EQ(tt.controller, "distributed");
  EXPECT_EQ(tt.trigger, json({{"policy", "always"}}));
  const pr::Scenario central = pr::scenario_variant(s, "centralized");
  EXPECT_EQ(central.controller, "centralized");
  const pr::Scenario plain = pr::scenario_variant(s, "no-control-term");
  EXPECT_DOUBLE_EQ(plain.weights.gamma, 0);
  EXPECT_EQ(plain.controller, "event");
  EXPECT_EQ(plain.trigger["eps_o"], 20);
  const pr::Scenario ahead = pr::scenario_variant(s, "ahead");
  EXPECT_EQ(ahead.trigger["conditions"], json({"E3-ahead", "E4-ahead", "E6"}));
  EXPECT_EQ(ahead.trigger["lookahead_periods"], 8);
  EXPECT_EQ(ahead.centroid_term, pr::CentroidTerm::kPaper);
  try {
    pr::scenario_variant(s, "eps-40-5");
    FAIL() << "no error for an unknown variant";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "variants");
    EXPECT_EQ(
        e.reason(),
        "unknown variant \"eps-40-5\"; did you mean \"eps-40-50\"? (known: eps-40-50, "
        "time-triggered, centralized, no-control-term, slot, own-share, ahead, ahead-capped)");
  }
  try {
    pr::scenario_variant(pr::scenario_from_json(with(example_document(1), "variants=[]")), "fast");
    FAIL() << "no error for a variant of a scenario without variants";
  } catch (const InputError& e) {
    EXPECT_EQ(e.reason(), "unknown variant \"fast\" (none known)");
  }
}

// --- round trip and defaults -----------------------------------------------------------------

TEST(ScenarioRoundTrip, ToJsonReadsBackToTheSameScenario) {
  for (int example : {1, 2, 3}) {
    const pr::Scenario s = pr::read_scenario_file(scenario_path(example));
    const json resolved = pr::to_json(s);
    const pr::Scenario again = pr::scenario_from_json(resolved);
    EXPECT_EQ(pr::to_json(again), resolved) << example;
    ASSERT_EQ(again.slots.size(), s.slots.size());
    for (std::size_t a = 0; a < s.slots.size(); ++a) expect_near(again.slots[a], s.slots[a]);
    EXPECT_EQ(resolved["desired_offsets"].size(), 3u);  // two edges and p_13
  }
}

TEST(ScenarioRoundTrip, DefaultsAreFilledIn) {
  json d = example_document(1);
  for (const char* key :
       {"schema", "description", "zones", "solver", "seed", "controller", "trigger", "variants"}) {
    d.erase(key);
  }
  d["weights"].erase("gamma");
  d["timing"].erase("duration_s");
  d["timing"].erase("quadrature_substeps");
  const pr::Scenario s = pr::scenario_from_json(d);
  const json r = pr::to_json(s);
  EXPECT_EQ(r["schema"], "etdmpc.scenario/1");
  EXPECT_EQ(r["description"], "");
  EXPECT_EQ(r["zones"], json::array());
  EXPECT_EQ(r["solver"], json({{"backend", "pso"}}));
  EXPECT_EQ(r["seed"], 1);
  EXPECT_EQ(r["controller"], "event");
  EXPECT_EQ(r["trigger"], json({{"policy", "always"}}));
  EXPECT_EQ(r["variants"], json::array());
  EXPECT_EQ(r["weights"]["gamma"], 0.0);
  EXPECT_EQ(r["weights"]["mu"], 0.0);
  EXPECT_EQ(r["timing"]["duration_s"], 108.0);
  EXPECT_EQ(r["timing"]["quadrature_substeps"], 5);
  EXPECT_EQ(pr::to_json(pr::scenario_from_json(r)), r);
}

TEST(ScenarioRoundTrip, OffsetGivenAsPjiIsWrittenAsPij) {
  json d = example_document(1);
  d["desired_offsets"][0] = {{"i", 2}, {"j", 1}, {"p_ij", {-1000, 1000}}};
  const pr::Scenario s = pr::scenario_from_json(d);
  expect_near(s.agents[0].offsets[0], {1000, -1000});
  expect_near(s.agents[1].offsets[0], {-1000, 1000});
  const json first = pr::to_json(s)["desired_offsets"][0];
  EXPECT_EQ(first["i"], 1);
  EXPECT_EQ(first["j"], 2);
  EXPECT_EQ(first["p_ij"], json({1000.0, -1000.0}));
}

TEST(ScenarioRoundTrip, ScenarioBuiltInCodeGetsTheReaderDefaults) {
  pr::Scenario s = pr::read_scenario_file(scenario_path(1));
  s.solver = nullptr;
  s.trigger = nullptr;
  s.controller.clear();
  s.variants = nullptr;
  const pr::Scenario again = pr::scenario_from_json(pr::to_json(s));
  EXPECT_EQ(again.solver, json({{"backend", "pso"}}));
  EXPECT_EQ(again.trigger, json({{"policy", "always"}}));
  EXPECT_EQ(again.controller, "event");
  EXPECT_EQ(again.variants, json::array());
}

TEST(ScenarioTiming, IntervalsAndInstants) {
  pr::Timing t;
  t.prediction_horizon = 4;
  t.update_period = 0.5;
  t.duration = 108;
  EXPECT_EQ(t.intervals(), 8);
  EXPECT_EQ(t.instants(), 216);  // t_c = 0, 0.5, ..., 107.5
  t.duration = 108.2;
  EXPECT_EQ(t.instants(), 217);  // 108 < 108.2 is one more
  t.duration = 0.5;
  EXPECT_EQ(t.instants(), 1);
  const json d = with(example_document(1), "timing.prediction_horizon_s=4.000000000001");
  EXPECT_EQ(pr::scenario_from_json(d).timing.intervals(), 8);  // inside the 1e-9 tolerance
}

// --- validation: every class of error names its field ----------------------------------------

TEST(ScenarioValidation, MissingUnknownAndWrongTypes) {
  const json base = example_document(1);
  json d = base;
  d.erase("name");
  expect_error(d, "name", {"missing required field"});
  d = base;
  d["weigths"] = d["weights"];
  d.erase("weights");
  expect_error(d, "weigths", {"unknown field", "did you mean \"weights\""});
  d = base;
  d["weights"]["alpah"] = 1;
  d["weights"].erase("alpha");
  expect_error(d, "weights.alpah", {"unknown field; did you mean \"alpha\"?"});
  expect_error(with(base, "limits.a_max=\"10\""), "limits.a_max", {"expected a number", "string"});
  expect_error(with(base, "agents[0].state.px=null"), "agents[0].state.px", {"expected a number"});
  d = base;
  d["limits"].erase("omega_max");
  expect_error(d, "limits.omega_max", {"missing"});
  d = base;
  d["agents"][0]["state"].erase("theta");
  expect_error(d, "agents[0].state.theta", {"missing"});
  expect_error(with(base, "name=\"\""), "name", {"empty"});
  expect_error(with(base, "schema=etdmpc.scenario/2"), "schema", {"etdmpc.scenario/1"});
  expect_error(json::array(), "(top level)", {"expected an object"});
}

TEST(ScenarioValidation, NonFiniteNumbers) {
  json d = example_document(1);
  d["agents"][0]["state"]["px"] = std::numeric_limits<double>::infinity();
  expect_error(d, "agents[0].state.px", {"finite"});
  d = example_document(1);
  d["weights"]["gamma"] = std::nan("");
  expect_error(d, "weights.gamma", {"finite"});
}

TEST(ScenarioValidation, MalformedAndOverflowingFiles) {
  const std::string file = testing::TempDir() + "scenario_test_bad.json";
  for (const char* text : {"{\"name\": \"x\",", "{\"name\": \"x\", \"seed\": 1e999}"}) {
    std::ofstream(file) << text;
    try {
      pr::read_scenario_file(file);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), file);
      EXPECT_NE(std::string(e.what()).find("malformed JSON"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  std::remove(file.c_str());
  try {
    pr::read_scenario_file(file);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(ScenarioValidation, Timing) {
  const json base = example_document(1);
  expect_error(with(base, "timing.prediction_horizon_s=0"), "timing.prediction_horizon_s",
               {"must be > 0"});
  expect_error(with(base, "timing.update_period_s=-0.5"), "timing.update_period_s",
               {"must be > 0"});
  expect_error(with(base, "timing.prediction_horizon_s=4.2"), "timing.prediction_horizon_s",
               {"4.2", "whole multiple", "0.5"});
  expect_error(with(base, "timing.prediction_horizon_s=0.25"), "timing.prediction_horizon_s",
               {"whole multiple"});
  expect_error(with(base, "timing.duration_s=0.2"), "timing.duration_s", {"shorter", "0.5"});
  expect_error(with(base, "timing.duration_s=0"), "timing.duration_s", {"must be > 0"});
  expect_error(with(base, "timing.quadrature_substeps=0"), "timing.quadrature_substeps", {"0"});
  expect_error(with(base, "timing.quadrature_substeps=2.5"), "timing.quadrature_substeps",
               {"whole number"});
}

TEST(ScenarioValidation, AgentsAndInitialStates) {
  const json base = example_document(1);
  expect_error(with(base, "agents=[]"), "agents", {"at least one"});
  expect_error(with(base, "agents[2].id=1"), "agents[2].id", {"already used by agents[0]"});
  expect_error(with(base, "agents[0].id=0"), "agents[0].id", {"positive"});
  const InputError e = error_of(with(base, "agents[1].state.v=300"));
  EXPECT_STREQ(e.what(),
               "agents[1].state.v: 300 is outside [limits.v_min, limits.v_max] = [60, 250]");
  expect_error(with(base, "agents[1].state.v=59.5"), "agents[1].state.v", {"59.5", "outside"});
  expect_error(with(base, "agents[0].neighbors=2"), "agents[0].neighbors", {"expected an array"});
  expect_error(with(base, "agents[0].extra=2"), "agents[0].extra", {"unknown field"});
}

TEST(ScenarioValidation, Topology) {
  const json base = example_document(1);
  expect_error(with(base, "agents[0].neighbors=[2, 7]"), "agents[0].neighbors[1]",
               {"agent 7 is not defined", "known ids: 1, 2, 3"});
  expect_error(with(base, "agents[0].neighbors=[2, 1]"), "agents[0].neighbors[1]",
               {"agent 1 lists itself"});
  expect_error(with(base, "agents[1].neighbors=[1, 3, 1]"), "agents[1].neighbors[2]",
               {"agent 1 is listed twice"});
  const InputError asymmetric = error_of(with(base, "agents[1].neighbors=[3]"));
  EXPECT_EQ(asymmetric.path(), "agents[0].neighbors");
  EXPECT_EQ(
      std::string(asymmetric.what())
          .rfind("agents[0].neighbors: agent 1 lists 2 as a neighbour but agent 2 does not list 1",
                 0),
      0u)
      << asymmetric.what();
  json d = base;
  d["agents"].push_back({{"id", 4}, {"state", d["agents"][0]["state"]}, {"neighbors", {5}}});
  d["agents"].push_back({{"id", 5}, {"state", d["agents"][0]["state"]}, {"neighbors", {4}}});
  expect_error(d, "agents", {"disconnected", "4, 5", "from agent 1"});
}

TEST(ScenarioValidation, DesiredOffsets) {
  const json base = example_document(1);
  expect_error(with(base, "desired_offsets[0].i=9"), "desired_offsets[0].i", {"agent 9"});
  expect_error(with(base, "desired_offsets[0].j=1"), "desired_offsets[0].j", {"equals i"});
  expect_error(with(base, "desired_offsets[0].p_ij=[1, 2, 3]"), "desired_offsets[0].p_ij",
               {"2 numbers"});
  json d = base;
  d["desired_offsets"].push_back({{"i", 2}, {"j", 1}, {"p_ij", {-1000, 999}}});
  expect_error(d, "desired_offsets[3].p_ij", {"p_21", "is not -p_12", "desired_offsets[0]"});
  d = base;
  d["desired_offsets"].push_back({{"i", 2}, {"j", 1}, {"p_ij", {-1000, 1000}}});
  EXPECT_NO_THROW(pr::scenario_from_json(d));  // p_ji = -p_ij given twice is harmless
  d = base;
  d["desired_offsets"].push_back(d["desired_offsets"][0]);
  expect_error(d, "desired_offsets[3]", {"duplicate", "p_12", "desired_offsets[0]"});
  d = base;
  d["desired_offsets"].erase(1);  // p_23: the edge 2-3 has none (p_13 is not an edge)
  expect_error(d, "desired_offsets", {"no offset", "2 and 3"});
  expect_error(with(base, "desired_offsets=5"), "desired_offsets", {"expected an array"});
}

TEST(ScenarioValidation, OffsetsInconsistentAroundACycle) {
  // p_13 10 m off p_12 + p_23: BFS from agent 1 places agent 3 by p_13, so p_23 closes the cycle.
  const InputError e = error_of(with(example_document(1), "desired_offsets[2].p_ij=[0, -1990]"));
  EXPECT_EQ(e.path(), "desired_offsets[1]");
  const std::string what = e.what();
  EXPECT_NE(what.find("p_23"), std::string::npos) << what;
  EXPECT_NE(what.find("disagrees by 10 m around a cycle"), std::string::npos) << what;
  // Within the relative tolerance 1e-6 (1 + |p_ij|) it is accepted.
  EXPECT_NO_THROW(
      pr::scenario_from_json(with(example_document(1), "desired_offsets[2].p_ij=[0, -2000.001]")));
}

TEST(ScenarioValidation, ReferenceZonesWeightsLimits) {
  const json base = example_document(1);
  expect_error(with(base, "reference.type=lin"), "reference.type", {"did you mean \"line\""});
  expect_error(with(base, "zones=[{\"center\": [0, 0], \"radius\": 0, \"d_safe\": 1, \"x\": 1}]"),
               "zones[0].x", {"unknown field"});
  const json zone = with(base, "weights.mu=1");
  expect_error(with(zone, "zones=[{\"center\": [0, 0], \"radius\": 0, \"d_safe\": 1}]"),
               "zones[0].radius", {"must be > 0"});
  expect_error(with(zone, "zones=[{\"center\": [0, 0], \"radius\": 1000, \"d_safe\": 900}]"),
               "zones[0].d_safe", {"900", "zones[0].radius = 1000"});
  json d = example_document(3);
  d["weights"].erase("mu");
  expect_error(d, "weights.mu", {"zones is non-empty"});
  expect_error(with(example_document(3), "weights.mu=0"), "weights.mu", {"must be > 0"});
  expect_error(with(with(base, "weights.alpha=0"), "weights.beta=0"), "weights", {"both 0"});
  expect_error(with(base, "weights.alpha=-1"), "weights.alpha", {"must be >= 0"});
  expect_error(with(base, "weights.gamma=-1"), "weights.gamma", {"must be >= 0"});
  expect_error(with(base, "weights.mu=-1"), "weights.mu", {"must be >= 0"});
  expect_error(with(base, "limits.a_max=0"), "limits.a_max", {"must be > 0"});
  expect_error(with(base, "limits.omega_max=-0.1"), "limits.omega_max", {"must be > 0"});
  expect_error(with(base, "limits.v_min=-1"), "limits.v_min", {"must be >= 0"});
  expect_error(with(base, "limits.v_max=60"), "limits.v_max", {"greater than limits.v_min = 60"});
}

// A reference no UAV can keep up with is refused at its field, whatever its speed (1e200 m/s
// once overflowed the arcs' speed to inf and failed inside the trajectory); a slow one is a
// reference like any other (its speed is not rounded to 0).
TEST(ScenarioValidation, TheReferenceSpeedIsAtMostVMax) {
  const json base = example_document(1);  // limits.v_max = 250 m/s
  const auto arcs = [&](const std::string& velocity) {
    return with(base, R"(reference={"type":"arcs","start":[0,0],"velocity":)" + velocity +
                          R"(,"turns":[]})");
  };
  expect_error(arcs("[1e200, 0]"), "reference.velocity", {"1e+200 m/s", "limits.v_max = 250"});
  expect_error(arcs("[200, 200]"), "reference.velocity", {"282.8", "limits.v_max = 250"});
  EXPECT_NO_THROW(pr::scenario_from_json(arcs("[250, 0]")));
  EXPECT_NO_THROW(pr::scenario_from_json(arcs("[1e-200, 0]")));
  expect_error(arcs("[0, 0]"), "reference.velocity", {"is [0, 0]"});
  expect_error(with(base, R"(reference={"type":"line","start":[0,0],"velocity":[0,-300]})"),
               "reference.velocity", {"300 m/s"});
  expect_error(with(base, R"(reference={"type":"polyline","waypoints":[{"t":0,"p":[0,0]},)"
                          R"({"t":10,"p":[1000,0]},{"t":11,"p":[1300,0]}]})"),
               "reference.waypoints[2]", {"300 m/s"});
}

TEST(ScenarioValidation, MetricsWindowIsReadCheckedAndWrittenOut) {
  const json base = example_document(1);
  EXPECT_EQ(pr::scenario_from_json(base).metrics.steady_after, 40.0);  // the paper's examples
  const pr::Scenario s = pr::scenario_from_json(with(base, R"(metrics={"steady_after_s":12.5})"));
  EXPECT_EQ(s.metrics.steady_after, 12.5);
  EXPECT_EQ(pr::to_json(s).at("metrics"), json({{"steady_after_s", 12.5},
                                                {"centroid_threshold_m", 30.0},
                                                {"pairwise_threshold_m", 30.0}}));
  EXPECT_EQ(pr::scenario_from_json(pr::to_json(s)).metrics.steady_after, 12.5);
  EXPECT_EQ(pr::scenario_from_json(with(base, R"(metrics={})")).metrics.steady_after, 40.0);
  expect_error(with(base, R"(metrics={"steady_after_s":-1})"), "metrics.steady_after_s", {">= 0"});
  expect_error(with(base, R"(metrics={"steady_after":40})"), "metrics.steady_after",
               {"did you mean \"steady_after_s\""});
  expect_error(with(base, "metrics=40"), "metrics", {"expected an object"});
}

TEST(ScenarioValidation, SafetyAndCostOptionsAreReadCheckedAndWrittenOut) {
  const json base = example_document(1);
  const pr::Scenario defaults = pr::scenario_from_json(base);
  EXPECT_TRUE(defaults.safety.escape_turn);  // safe unless asked otherwise
  EXPECT_EQ(defaults.safety.margin, 0.0);
  EXPECT_EQ(defaults.centroid_term, pr::CentroidTerm::kPaper);
  EXPECT_EQ(defaults.weights.consistency, 0.0);
  EXPECT_EQ(defaults.weights.control_rate, 0.0);
  EXPECT_EQ(defaults.zone_detour, pr::ZoneDetour::kNone);
  json d = with(base, R"(safety={"avoidance":"off","margin_m":50})");
  d = with(d, "centroid_term=own-share");
  d = with(d, "zone_detour=lateral");
  d = with(d, "weights.consistency=2");
  d = with(d, "weights.control_rate=30");
  const pr::Scenario s = pr::scenario_from_json(d);
  EXPECT_FALSE(s.safety.escape_turn);
  EXPECT_EQ(s.safety.margin, 50.0);
  EXPECT_EQ(s.centroid_term, pr::CentroidTerm::kOwnShare);
  EXPECT_EQ(s.weights.consistency, 2.0);
  EXPECT_EQ(s.weights.control_rate, 30.0);
  EXPECT_EQ(s.zone_detour, pr::ZoneDetour::kLateral);
  const pr::Scenario back = pr::scenario_from_json(pr::to_json(s));
  EXPECT_EQ(pr::to_json(back), pr::to_json(s));
  expect_error(with(base, R"(safety={"avoidance":"escape_turn"})"), "safety.avoidance",
               {"did you mean \"escape-turn\""});
  expect_error(with(base, R"(safety={"margin_m":-1})"), "safety.margin_m", {">= 0"});
  expect_error(with(base, "centroid_term=slots"), "centroid_term", {"did you mean \"slot\""});
  expect_error(with(base, "zone_detour=lateal"), "zone_detour", {"did you mean \"lateral\""});
  expect_error(with(base, "weights.consistency=-1"), "weights.consistency", {">= 0"});
}

TEST(ScenarioValidation, SolverTriggerSeedController) {
  const json base = example_document(1);
  expect_error(with(base, "solver=pso"), "solver", {"expected an object"});
  expect_error(with(base, "solver={}"), "solver.backend", {"missing"});
  expect_error(with(base, "trigger=[]"), "trigger", {"expected an object"});
  expect_error(with(base, "seed=-1"), "seed", {"negative"});
  expect_error(with(base, "seed=1.5"), "seed", {"whole number"});
  // The controller's name is checked where controllers are made (mpc/controller.hpp): the
  // scenario only holds it, as a string.
  EXPECT_EQ(pr::scenario_from_json(with(base, "controller=distributd")).controller, "distributd");
  expect_error(with(base, "controller=7"), "controller", {"expected a string"});
  EXPECT_EQ(pr::scenario_from_json(with(base, "seed=42")).seed, 42u);
}

TEST(ScenarioValidation, Variants) {
  const json base = example_document(1);
  expect_error(with(base, "variants[1].name=eps-40-50"), "variants[1].name",
               {"already used by variants[0]"});
  json d = base;
  d["variants"][0].erase("name");
  expect_error(d, "variants[0].name", {"missing"});
  expect_error(with(base, "variants[3].set={\"weights.gamma\": -1}"), "variants[3].set",
               {"weights.gamma: -1 must be >= 0"});
  expect_error(with(base, "variants[0].set={\"weights.gamma_\": 1}"), "variants[0].set",
               {"weights.gamma_", "did you mean \"gamma\""});
  expect_error(with(base, "variants[0].set={\"zones[0].d_safe\": 1800}"), "variants[0].set",
               {"zones[0].d_safe", "zones does not exist"});
  expect_error(with(base, "variants[0].set=[1]"), "variants[0].set", {"expected an object"});
  expect_error(with(base, "variants[2].controller=7"), "variants[2].controller",
               {"expected a string"});
  expect_error(with(base, "variants[0].sett=1"), "variants[0].sett", {"did you mean \"set\""});
  expect_error(with(base, "variants={}"), "variants", {"expected an array"});
}

// --- overrides (common/json_path.hpp) reach the reader ----------------------------------------

TEST(ScenarioOverride, OverriddenFieldsAreReadAndCreatedKeysChecked) {
  json d = example_document(1);
  d = with(d, "weights.gamma=0");
  d = with(d, "controller=distributed");  // not JSON: taken as a string
  d = with(d, "agents[0].state.v=140");
  d = with(d, "trigger.eps_o=40");  // a missing last key is created
  const pr::Scenario s = pr::scenario_from_json(d);
  EXPECT_DOUBLE_EQ(s.weights.gamma, 0);
  EXPECT_DOUBLE_EQ(s.agents[0].initial_state.v, 140);
  EXPECT_EQ(s.controller, "distributed");
  EXPECT_EQ(s.trigger["eps_o"], 40);
  // A created key that the reader does not know is reported with a suggestion.
  expect_error(with(d, "weights.alpah=1"), "weights.alpah", {"did you mean \"alpha\""});
}

}  // namespace

namespace {

TEST(ScenarioZoneModel, DefaultIsThePenaltyAndTheConstraintModelReadsBack) {
  EXPECT_EQ(pr::scenario_from_json(example_document(3)).zone_model, pr::ZoneModel::kPaperPenalty);
  json d = with(example_document(3), "zone_model=clearance-constraint");
  d = with(d, "zone_margin=50");
  const pr::Scenario s = pr::scenario_from_json(d);
  EXPECT_EQ(s.zone_model, pr::ZoneModel::kClearanceConstraint);
  EXPECT_EQ(s.zone_margin, 50.0);
  const pr::Scenario back = pr::scenario_from_json(pr::to_json(s));
  EXPECT_EQ(back.zone_model, pr::ZoneModel::kClearanceConstraint);
  EXPECT_EQ(back.zone_margin, 50.0);
  // mu is not needed when the constraints keep UAVs out.
  d.at("weights").erase("mu");
  EXPECT_NO_THROW(pr::scenario_from_json(d));
}

TEST(ScenarioZoneModel, BadModelAndNegativeMarginNameTheirField) {
  expect_error(with(example_document(3), "zone_model=clearance-constrain"), "zone_model",
               {"zone_model: unknown zone model \"clearance-constrain\"; did you mean "
                "\"clearance-constraint\"? (known: paper-penalty, clearance-constraint)"});
  expect_error(with(example_document(3), "zone_margin=-1"), "zone_margin", {"negative"});
}

}  // namespace

// --- the imperfect world: network, wind, sensor noise, faults ----------------------------------

namespace {

TEST(ScenarioImperfections, AllOffByDefaultAndNotWrittenOut) {
  const pr::Scenario s = pr::scenario_from_json(example_document(1));
  EXPECT_TRUE(s.network.ideal());
  EXPECT_FALSE(s.wind.active());
  EXPECT_FALSE(s.sensor_noise.active());
  EXPECT_TRUE(s.faults.empty());
  const json out = pr::to_json(s);
  for (const char* key : {"network", "wind", "sensor_noise", "faults"}) {
    EXPECT_FALSE(out.contains(key)) << key;
  }
}

TEST(ScenarioImperfections, EverySettingReadsBackFromItsJson) {
  json d = example_document(1);
  d["network"] = {{"loss", 0.1},
                  {"outages", {{{"from", 1}, {"to", 2}, {"start_s", 10}, {"end_s", 20}}}},
                  {"burst", {{"enter", 0.05}, {"leave", 0.5}, {"loss_bad", 0.9}}},
                  {"delay_periods", 1},
                  {"delay_jitter_periods", 2},
                  {"bandwidth", 3},
                  {"bandwidth_scope", "network"},
                  {"priority", "index"},
                  {"transmit", "on-change"},
                  {"heartbeat_periods", 4},
                  {"relay", "with-own"},
                  {"change_tolerance_m", 2.5},
                  {"delay_compensation", "off"},
                  {"commit_periods", 2}};
  d["wind"] = {{"speed_mps", 8}, {"direction_deg", 45}, {"gust_mps", 2}, {"gust_time_s", 3}};
  d["sensor_noise"] = {{"position_m", 1.5}, {"heading_rad", 0.01}, {"speed_mps", 0.5}};
  d["faults"] = {{{"agent", 3}, {"at_s", 50}, {"kind", "lost"}}};
  const pr::Scenario s = pr::scenario_from_json(d);
  EXPECT_EQ(s.network.outages.size(), 1u);
  EXPECT_EQ(s.network.outages[0].from, s.index_of(1));
  EXPECT_EQ(s.network.transmit, pr::Transmit::kOnChange);
  EXPECT_EQ(s.network.bandwidth_scope, pr::BandwidthScope::kNetwork);
  EXPECT_EQ(s.network.delay_compensation, pr::NetworkModel::DelayCompensation::kOff);
  EXPECT_FALSE(s.network.compensates_delay());
  EXPECT_EQ(s.network.commit_periods, 2);
  EXPECT_EQ(s.faults[0].agent, s.index_of(3));
  EXPECT_EQ(s.faults[0].kind, pr::FaultKind::kLost);
  const json out = pr::to_json(s);
  for (const char* key : {"network", "wind", "sensor_noise", "faults"}) {
    EXPECT_EQ(out[key], d[key]) << key;
  }
  EXPECT_EQ(pr::to_json(pr::scenario_from_json(out)), out);
}

TEST(ScenarioImperfections, BadSettingsNameTheFieldAndTheFix) {
  const json d = example_document(1);
  expect_error(with(d, "network.loss=1.5"), "network.loss", {"outside [0, 1]"});
  expect_error(with(d, "network.loss=\"high\""), "network.loss", {"number"});
  expect_error(with(d, "network.transmit=\"onchange\""), "network.transmit",
               {"unknown transmission policy", "did you mean \"on-change\""});
  expect_error(with(d, "network.delay_periods=-1"), "network.delay_periods", {"[0, 10000]"});
  expect_error(with(d, "network.delay_periods=1.5"), "network.delay_periods", {"whole number"});
  expect_error(with(d, "network.heartbeat_periods=0"), "network.heartbeat_periods", {"[1, 10000]"});
  expect_error(with(d, "network.bandwith=2"), "network.bandwith", {"did you mean \"bandwidth\""});
  expect_error(with(d, "network.bandwidth_scope=\"everyone\""), "network.bandwidth_scope",
               {"receiver", "network"});
  expect_error(with(d, "network.priority=\"age\""), "network.priority", {"staleness", "index"});
  expect_error(with(d, "network.relay=\"later\""), "network.relay", {"immediate", "with-own"});
  expect_error(with(d, "network.change_tolerance_m=-1"), "network.change_tolerance_m",
               {"negative"});
  expect_error(with(d, R"(network.burst={"enter": 0.1, "leave": 0})"), "network.burst.leave",
               {"for good"});
  expect_error(with(d, R"(network.outages=[{"from": 1, "to": 3, "start_s": 1, "end_s": 2}])"),
               "network.outages[0].to", {"not a neighbour"});
  expect_error(with(d, R"(network.outages=[{"from": 1, "to": 2, "start_s": 5, "end_s": 2}])"),
               "network.outages[0].end_s", {"not after"});
  expect_error(with(d, "netwrok.loss=0.1"), "netwrok", {"did you mean \"network\""});
  expect_error(with(d, "wind.speed_mps=-3"), "wind.speed_mps", {"negative"});
  expect_error(with(d, "wind.gust_time_s=0"), "wind.gust_time_s", {"> 0"});
  expect_error(with(d, "sensor_noise.position_m=-1"), "sensor_noise.position_m", {"negative"});
  expect_error(with(d, R"(faults=[{"agent": 9, "at_s": 5, "kind": "silent"}])"), "faults[0].agent",
               {"not the id of any UAV"});
  expect_error(with(d, R"(faults=[{"agent": 1, "at_s": 5}])"), "faults[0].kind", {"missing"});
  expect_error(with(d, R"(faults=[{"agent": 1, "at_s": 5, "kind": "dead"}])"), "faults[0].kind",
               {"unknown fault kind", "silent", "lost"});
  expect_error(with(d, R"(faults=[{"agent": 1, "at_s": -5, "kind": "lost"}])"), "faults[0].at_s",
               {"negative"});
  expect_error(with(d, R"(faults=[{"agent": 1, "at_s": 5, "kind": "lost"},
                                  {"agent": 1, "at_s": 7, "kind": "silent"}])"),
               "faults[1].agent", {"already has a fault"});
  expect_error(with(d, R"(faults={"agent": 1})"), "faults", {"array"});
}

// Failure detection: off unless asked for; its window derived from the heartbeat and the loss
// when not given (the least m >= 2 with loss^m <= 1e-6 quiet spells of one send each).
TEST(ScenarioImperfections, FaultDetectionDefaultsAndItsDerivedWindow) {
  const json d = example_document(1);
  EXPECT_FALSE(pr::scenario_from_json(d).fault_detection.enabled);
  EXPECT_FALSE(pr::to_json(pr::scenario_from_json(d)).contains("fault_detection"));
  const pr::Scenario on = pr::scenario_from_json(with(d, R"(fault_detection={"enabled": true})"));
  EXPECT_TRUE(on.fault_detection.enabled);
  EXPECT_EQ(on.fault_detection.after_periods, 2);  // a lossless link: two sends missed
  // 10 % loss: 0.1^6 = 1e-6, six sends in a row; on-change with a heartbeat of 8: 8 periods each.
  EXPECT_EQ(pr::scenario_from_json(with(with(d, "network.loss=0.1"), "fault_detection={}"))
                .fault_detection.after_periods,
            6);
  json onchange = with(with(d, "network.loss=0.1"), "network.transmit=\"on-change\"");
  EXPECT_EQ(
      pr::scenario_from_json(with(onchange, "fault_detection={}")).fault_detection.after_periods,
      48);
  // 30 % loss: 0.3^11 = 1.8e-6, 0.3^12 = 5.3e-7.
  EXPECT_EQ(pr::scenario_from_json(with(with(d, "network.loss=0.3"), "fault_detection={}"))
                .fault_detection.after_periods,
            12);
  const json out = pr::to_json(on);
  EXPECT_EQ(pr::to_json(pr::scenario_from_json(out)), out);
}

TEST(ScenarioImperfections, BadFaultDetectionSettingsNameTheField) {
  const json d = example_document(1);
  json onchange = with(d, "network.transmit=\"on-change\"");
  expect_error(with(onchange, R"(fault_detection={"after_periods": 5})"),
               "fault_detection.after_periods", {"shorter than", "heartbeat", ">= 8"});
  expect_error(
      with(with(d, "network.delay_jitter_periods=2"), R"(fault_detection={"after_periods": 2})"),
      "fault_detection.after_periods", {">= 3"});
  expect_error(with(d, R"(fault_detection={"after_periods": 0})"), "fault_detection.after_periods",
               {"[1, 10000]"});
  expect_error(with(d, R"(fault_detection={"keep_clear_m": -1})"), "fault_detection.keep_clear_m",
               {"negative"});
  expect_error(with(d, R"(fault_detection={"uncertainty_mps": -0.5})"),
               "fault_detection.uncertainty_mps", {"negative"});
  expect_error(with(d, R"(fault_detection={"after": 3})"), "fault_detection.after",
               {"unknown field", "after_periods"});
}

}  // namespace
