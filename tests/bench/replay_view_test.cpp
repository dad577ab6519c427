// The replay's data against the record it comes from and the summary's own numbers, its
// refusals of records it cannot show, and the page's escaping of the data.
#include "bench/replay_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <gtest/gtest.h>

#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "tests/bench/example_flight_support.hpp"
#include "tests/input_error_support.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

using test_support::example_flight;

class ReplayData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    run_ = new mpc::RunResult(example_flight(20.0));
    record_ = new json(mpc::run_record(*run_));
  }
  static void TearDownTestSuite() {
    delete run_;
    delete record_;
  }
  static mpc::RunResult* run_;
  static json* record_;
};
mpc::RunResult* ReplayData::run_ = nullptr;
json* ReplayData::record_ = nullptr;

TEST_F(ReplayData, PositionsAndDecisionsAreTheRecordsOwn) {
  const json data = replay_data(*record_, "r.json");
  const auto& steps = run_->loop.steps;
  ASSERT_EQ(data.at("times").size(), steps.front().size());
  ASSERT_EQ(data.at("x").size(), steps.size());
  const auto conditions = data.at("conditions").get<std::vector<std::string>>();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    for (std::size_t k = 0; k < steps[i].size(); ++k) {
      const mpc::StepRecord& s = steps[i][k];
      EXPECT_EQ(data["times"][k].get<double>(), s.t);
      // Exactly: a test in the browser compares the drawn positions to the record to 1e-6 m.
      EXPECT_EQ(data["x"][i][k].get<double>(), s.state.px);
      EXPECT_EQ(data["y"][i][k].get<double>(), s.state.py);
      const int flags = data["flags"][i][k].get<int>();
      EXPECT_EQ((flags & 1) != 0, s.solved()) << i << " " << k;
      if (s.solved()) {
        EXPECT_EQ(conditions.at((flags >> 8) - 1), s.fired.front());
      }
      EXPECT_EQ((flags & 2) != 0, s.avoiding);
    }
  }
}

TEST_F(ReplayData, SeriesAreTheSummarysNumbers) {
  const json data = replay_data(*record_, "r.json");
  const json& series = data.at("series");
  const mpc::FormationErrors errors = mpc::formation_errors(run_->scenario, run_->loop);
  for (std::size_t k = 0; k < errors.t.size(); ++k) {
    EXPECT_NEAR(series["centroid"][k].get<double>(), errors.centroid[k], 5.1e-4);
    EXPECT_NEAR(series["pairwise"][k].get<double>(), errors.pairwise[k], 5.1e-4);
  }
  // Solves per instant add up to the summary's solves per condition.
  std::map<std::string, int> by_condition;
  for (const auto& [condition, counts] : series.at("solves").items()) {
    for (const json& n : counts) by_condition[condition] += n.get<int>();
  }
  for (const auto& [condition, per_agent] : run_->summary.solves_by_condition) {
    int total = 0;
    for (int n : per_agent) total += n;
    EXPECT_EQ(by_condition[condition], total) << condition;
  }
  // At the instants, never closer than the summary's least over every sub-step.
  double clearance = std::numeric_limits<double>::infinity();
  double separation = std::numeric_limits<double>::infinity();
  for (const json& v : series.at("zone_clearance"))
    clearance = std::min(clearance, v.get<double>());
  for (const json& v : series.at("separation")) separation = std::min(separation, v.get<double>());
  EXPECT_GE(clearance, *run_->summary.least_zone_clearance() - 1e-3);
  // By hand at the last instant: the least distance to a zone's edge.
  const std::size_t last = run_->loop.steps.front().size() - 1;
  double edge = std::numeric_limits<double>::infinity();
  for (const auto& agent : run_->loop.steps) {
    const Eigen::Vector2d p(agent[last].state.px, agent[last].state.py);
    for (const auto& z : run_->scenario.zones)
      edge = std::min(edge, (p - z.center).norm() - z.radius);
  }
  EXPECT_NEAR(series["zone_clearance"][last].get<double>(), edge, 5.1e-4);
  EXPECT_GE(separation, run_->summary.least_separation->m - 1e-3);
}

TEST_F(ReplayData, SlotsAreThePlannedFormation) {
  const json data = replay_data(*record_, "r.json");
  const auto& steps = run_->loop.steps;
  const auto edges = run_->scenario.edges();
  for (std::size_t k = 0; k < steps.front().size(); ++k) {
    // The slots' mean is the planned centre, and the links drawn from them (p_i - p_j against
    // slot_i - slot_j) give the pairwise error the summary measures (slots rounded to 1 cm).
    double mean_x = 0.0, mean_y = 0.0, pairwise = 0.0;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      mean_x += data["slot_x"][i][k].get<double>() / static_cast<double>(steps.size());
      mean_y += data["slot_y"][i][k].get<double>() / static_cast<double>(steps.size());
    }
    const Eigen::Vector2d centre = run_->scenario.formation_center(steps.front()[k].t);
    EXPECT_NEAR(mean_x, centre.x(), 0.01);
    EXPECT_NEAR(mean_y, centre.y(), 0.01);
    for (const auto& [i, j] : edges) {
      const double ex = steps[i][k].state.px - steps[j][k].state.px -
                        (data["slot_x"][i][k].get<double>() - data["slot_x"][j][k].get<double>());
      const double ey = steps[i][k].state.py - steps[j][k].state.py -
                        (data["slot_y"][i][k].get<double>() - data["slot_y"][j][k].get<double>());
      pairwise = std::max(pairwise, std::hypot(ex, ey));
    }
    EXPECT_NEAR(pairwise, data["series"]["pairwise"][k].get<double>(), 0.03);
  }
}

TEST_F(ReplayData, RefusesStepsItCannotShow) {
  using test_support::error_of;
  json r = *record_;
  r["agents"][1]["steps"][2]["state"] = json::array({1.0, 2.0});
  InputError e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: agents[1].steps[2].state");
  r = *record_;
  r["agents"][0]["steps"][3].erase("fired");
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: agents[0].steps[3].fired");
  EXPECT_EQ(e.reason(), "missing");
  r = *record_;
  r["agents"][0]["steps"][0]["fired"] = json::array();  // it solved at t_0
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: agents[0].steps[0].fired");
  r = *record_;
  r["agents"][2]["steps"][1]["t"] = 7.25;
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: agents[2].steps[1].t");
  r = *record_;
  r["agents"].erase(2);
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: agents");
  r = *record_;
  r["agents"][0]["id"] = 9;
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: agents[0].id");
  r = *record_;
  r["agents"] = json::object();
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: agents");
  r = *record_;
  r["summary"]["passages"] = 3;
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path(), "r.json: summary.passages");
  r = *record_;
  r["scenario"]["zones"][0]["radius"] = -1.0;
  e = error_of([&] { replay_data(r, "r.json"); });
  EXPECT_EQ(e.path().rfind("r.json: scenario.zones[0]", 0), 0u) << e.what();
}

TEST(ReplayPage, NoTextInTheDataCanEndItsScriptElement) {
  const std::string page = "<script>/*ETDMPC_VIEW_DATA*/</script>";
  const json data = {{"name", "</script><script>alert(1)</script><!-- \xc3\xa9"}};
  const std::string out = replay_page(page, data);
  EXPECT_EQ(out.find('<', 1), out.rfind("</script>"));  // only the template's own
  const std::string inside = out.substr(8, out.size() - 8 - 9);
  EXPECT_EQ(json::parse(inside), data);  // and it reads back as it was
  for (unsigned char c : out) EXPECT_LT(c, 0x80);
  EXPECT_THROW(replay_page("<html></html>", data), std::logic_error);
}

}  // namespace
}  // namespace etdmpc::bench
