// A flight's MCAP recording against the record it comes from: one message per topic and
// instant at the instant's flight time, the record's positions and decisions, the summary's
// errors, the zones of the scenario, and the schemas as the repository holds them. Read back by
// the independent reader of mcap_reader_support.hpp.
#include "bench/mcap_export.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>

#include <gtest/gtest.h>

#include "bench/replay_view.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"
#include "tests/bench/example_flight_support.hpp"
#include "tests/bench/mcap_reader_support.hpp"
#include "tests/input_error_support.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;
using test_support::McapCursor;

using test_support::example_flight;

struct Channel {
  std::string topic, encoding, schema_name, schema_encoding;
  std::string_view schema_data;
};

class McapRecording : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    run_ = new mpc::RunResult(example_flight(10.0));
    recording_ =
        new McapExport(mcap_from_replay(replay_data(mpc::run_record(*run_), "r.json"), "r.json"));
  }
  static void TearDownTestSuite() {
    delete run_;
    delete recording_;
  }
  /// The channels, from the summary's Schema and Channel records.
  static std::map<int, Channel> channels() {
    const std::string& file = recording_->bytes;
    std::map<int, std::pair<std::string, std::pair<std::string, std::string_view>>> schemas;
    std::map<int, Channel> out;
    const auto records =
        test_support::mcap_records(std::string_view(file).substr(8, file.size() - 16));
    bool summary = false;
    for (const auto& r : records) {
      summary = summary || r.op == 0x0F;  // after Data End
      if (!summary) continue;
      McapCursor c(r.content);
      if (r.op == 0x03) {
        const int id = static_cast<int>(c.uint(2));
        const std::string name(c.prefixed());
        const std::string encoding(c.prefixed());
        schemas[id] = {name, {encoding, c.prefixed()}};
      } else if (r.op == 0x04) {
        const int id = static_cast<int>(c.uint(2));
        const int schema = static_cast<int>(c.uint(2));
        Channel ch;
        ch.topic = c.prefixed();
        ch.encoding = c.prefixed();
        ch.schema_name = schemas.at(schema).first;
        ch.schema_encoding = schemas.at(schema).second.first;
        ch.schema_data = schemas.at(schema).second.second;
        out[id] = ch;
      }
    }
    return out;
  }
  /// The messages on `topic`, decoded, with their log times.
  static std::vector<std::pair<std::uint64_t, json>> on(const std::string& topic) {
    const auto ch = channels();
    std::vector<std::pair<std::uint64_t, json>> out;
    for (const auto& m : test_support::mcap_messages(recording_->bytes)) {
      if (ch.at(m.channel).topic != topic) continue;
      EXPECT_EQ(m.publish_time, m.log_time);
      out.emplace_back(m.log_time, json::parse(m.data));
    }
    return out;
  }
  static mpc::RunResult* run_;
  static McapExport* recording_;
};
mpc::RunResult* McapRecording::run_ = nullptr;
McapExport* McapRecording::recording_ = nullptr;

TEST_F(McapRecording, OneMessagePerTopicAndInstantAtItsFlightTime) {
  const auto& steps = run_->loop.steps;
  const std::size_t instants = steps.front().size();
  ASSERT_GT(instants, 10u);
  EXPECT_EQ(recording_->instants, instants);
  EXPECT_EQ(recording_->uavs, 3u);
  for (const char* topic : {"/uavs", "/slots", "/poses", "/metrics"}) {
    const auto messages = on(topic);
    ASSERT_EQ(messages.size(), instants) << topic;
    EXPECT_EQ(recording_->messages.at(topic), instants);
    for (std::size_t k = 0; k < instants; ++k) {
      // The record's instants are k * delta: 0.5 s in Example 3.
      EXPECT_EQ(messages[k].first, static_cast<std::uint64_t>(k) * 500'000'000u) << topic;
      EXPECT_DOUBLE_EQ(steps.front()[k].t * 1e9, static_cast<double>(messages[k].first));
    }
  }
  for (const char* topic : {"/zones", "/reference"}) {
    const auto messages = on(topic);
    ASSERT_EQ(messages.size(), 1u) << topic;
    EXPECT_EQ(messages.front().first, 0u);
  }
  EXPECT_EQ(recording_->messages.size(), 6u);
}

TEST_F(McapRecording, ChannelsAreJsonWithTheRepositorysSchemas) {
  const std::map<std::string, std::string> expected = {
      {"/uavs", "foxglove.SceneUpdate"},   {"/slots", "foxglove.SceneUpdate"},
      {"/zones", "foxglove.SceneUpdate"},  {"/reference", "foxglove.SceneUpdate"},
      {"/poses", "foxglove.PosesInFrame"}, {"/metrics", "etdmpc.Metrics"}};
  const auto ch = channels();
  ASSERT_EQ(ch.size(), expected.size());
  for (const auto& [id, c] : ch) {
    EXPECT_EQ(c.schema_name, expected.at(c.topic)) << c.topic;
    EXPECT_EQ(c.encoding, "json");
    EXPECT_EQ(c.schema_encoding, "jsonschema");
    std::ifstream in(std::string(ETDMPC_SOURCE_DIR) + "/bench/mcap_schemas/" + c.schema_name +
                     ".json");
    const std::string file{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    EXPECT_EQ(c.schema_data, file) << c.schema_name;  // embedded byte for byte
  }
}

TEST_F(McapRecording, PosesAndDecisionsAreTheRecordsOwn) {
  const auto& steps = run_->loop.steps;
  const auto poses = on("/poses");
  const auto uavs = on("/uavs");
  for (std::size_t k = 0; k < poses.size(); ++k) {
    ASSERT_EQ(poses[k].second.at("poses").size(), steps.size());
    EXPECT_EQ(poses[k].second.at("frame_id"), "world");
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const mpc::StepRecord& s = steps[i][k];
      const json& p = poses[k].second["poses"][i];
      EXPECT_EQ(p["position"]["x"].get<double>(), s.state.px);  // exactly
      EXPECT_EQ(p["position"]["y"].get<double>(), s.state.py);
      // A yaw of theta: (0, 0, sin(theta/2), cos(theta/2)).
      const double yaw =
          2 * std::atan2(p["orientation"]["z"].get<double>(), p["orientation"]["w"].get<double>());
      EXPECT_NEAR(std::remainder(yaw - s.state.theta, 2 * std::numbers::pi), 0.0, 2e-4);
      const json& e = uavs[k].second["entities"][i];
      EXPECT_EQ(e["id"], "uav " + std::to_string(run_->scenario.agents[i].id));
      const std::string state = e["metadata"][1]["value"];
      if (s.avoiding) {
        EXPECT_EQ(state, "escape turn");
      } else if (s.solved()) {
        EXPECT_EQ(state.rfind("solved " + s.fired.front(), 0), 0u) << state;
      } else {
        EXPECT_EQ(state, "flying");
      }
    }
  }
}

TEST_F(McapRecording, MetricsAreTheSummarysNumbers) {
  const auto& steps = run_->loop.steps;
  const auto metrics = on("/metrics");
  const mpc::FormationErrors errors = mpc::formation_errors(run_->scenario, run_->loop);
  int solves = 0;
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    const json& m = metrics[k].second;
    int solved = 0;
    for (const auto& agent : steps) solved += agent[k].solved() ? 1 : 0;
    EXPECT_EQ(m.at("solves_total").get<int>(), solved) << k;
    solves += solved;
    EXPECT_NEAR(m.at("centroid_error_m").get<double>(), errors.centroid[k], 5.1e-4);
    EXPECT_NEAR(m.at("pairwise_error_m").get<double>(), errors.pairwise[k], 5.1e-4);
    EXPECT_EQ(m.at("centroid_threshold_m"), run_->scenario.metrics.centroid_threshold);
    EXPECT_TRUE(m.at("zone_clearance_m").is_number());  // Example 3 has zones
    EXPECT_TRUE(m.at("separation_min_m").is_null());    // and no separation constraint
  }
  int summary = 0;
  for (const auto& [condition, per_agent] : run_->summary.solves_by_condition) {
    for (int n : per_agent) summary += n;
  }
  EXPECT_EQ(solves, summary);
}

TEST_F(McapRecording, ZonesAreTheScenarios) {
  const auto zones = on("/zones");
  const json& entities = zones.front().second.at("entities");
  ASSERT_EQ(entities.size(), run_->scenario.zones.size());
  for (std::size_t z = 0; z < entities.size(); ++z) {
    const auto& zone = run_->scenario.zones[z];
    const json& cylinder = entities[z]["cylinders"][0];
    EXPECT_EQ(cylinder["size"]["x"].get<double>(), 2 * zone.radius);
    EXPECT_EQ(cylinder["pose"]["position"]["x"].get<double>(), zone.center.x());
    const json& ring = entities[z]["lines"][0];
    EXPECT_EQ(ring["type"], 1);  // LINE_LOOP
    for (const json& p : ring["points"]) {
      const double r = std::hypot(p["x"].get<double>() - zone.center.x(),
                                  p["y"].get<double>() - zone.center.y());
      EXPECT_NEAR(r, zone.d_safe, 0.01);
    }
  }
}

TEST_F(McapRecording, NamesItsRecordAndIsTheSameEachTime) {
  EXPECT_NE(recording_->bytes.find(mcap_source_marker("some/folder/r.json")), std::string::npos);
  EXPECT_EQ(recording_->bytes.find(mcap_source_marker("other.json")), std::string::npos);
  const McapExport again =
      mcap_from_replay(replay_data(mpc::run_record(*run_), "r.json"), "r.json");
  EXPECT_EQ(again.bytes, recording_->bytes);
}

TEST(McapFlightTime, NanosecondsToTheNearest) {
  EXPECT_EQ(flight_time_ns(0.0, "t"), 0u);
  EXPECT_EQ(flight_time_ns(0.5, "t"), 500'000'000u);
  EXPECT_EQ(flight_time_ns(0.1 * 3, "t"), 300'000'000u);  // 0.30000000000000004 s
  EXPECT_EQ(flight_time_ns(1e-9, "t"), 1u);
  EXPECT_EQ(flight_time_ns(86400.0, "t"), 86'400'000'000'000u);
  using test_support::error_of;
  EXPECT_EQ(error_of([] { flight_time_ns(-0.5, "r.json: t"); }).path(), "r.json: t");
  error_of([] { flight_time_ns(std::numeric_limits<double>::quiet_NaN(), "t"); });
  error_of([] { flight_time_ns(1e11, "t"); });
}

}  // namespace
}  // namespace etdmpc::bench
