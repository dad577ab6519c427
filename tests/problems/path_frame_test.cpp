// Desired offsets in the reference's path frame (scenario "offsets_frame": "path"): the rotation
// follows the reference's heading, the local and central FHOCPs charge the rotated offsets (the
// same cost as a problem built by hand with the offsets turned), gradients match central
// differences, and the FHOCP file keeps the rotation.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "fhocp_test_support.hpp"
#include "problems/central_fhocp.hpp"
#include "problems/fhocp_builder.hpp"
#include "problems/fhocp_file.hpp"
#include "problems/local_fhocp.hpp"
#include "problems/prediction.hpp"
#include "problems/scenario.hpp"

namespace etdmpc::problems {
namespace {

using Vector = Eigen::VectorXd;
using testing::central_difference_gradient;
using testing::random_plan;

// Example 1 with an arcs reference: straight along +x, then from t = 2 s a left turn at
// 0.05 rad/s for 20 s (one radian), offsets in the path frame.
Scenario turning_example1(OffsetsFrame frame) {
  Scenario s =
      read_scenario_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json");
  s.reference = ReferenceTrajectory::arcs({-1000, 0}, {150, 0}, {{2.0, 20.0, 0.05}});
  s.offsets_frame = frame;
  return s;
}

TEST(PathFrame, TheRotationIsTheReferencesHeadingChange) {
  const Scenario world = turning_example1(OffsetsFrame::kWorld);
  const Scenario path = turning_example1(OffsetsFrame::kPath);
  const Eigen::Vector2d offset(1000, -1000);
  for (double t : {0.0, 1.0, 2.0, 12.0, 22.0, 50.0}) {
    EXPECT_EQ(world.offset_at(offset, t), offset) << t;  // exactly as given
    const double angle = 0.05 * std::clamp(t - 2.0, 0.0, 20.0);
    const Eigen::Vector2d turned = path.offset_at(offset, t);
    EXPECT_NEAR(turned.x(), 1000 * std::cos(angle) + 1000 * std::sin(angle), 1e-9) << t;
    EXPECT_NEAR(turned.y(), 1000 * std::sin(angle) - 1000 * std::cos(angle), 1e-9) << t;
  }
  // A quarter turn takes (1000, 0) to (0, 1000).
  Scenario quarter = path;
  quarter.reference =
      ReferenceTrajectory::arcs({0, 0}, {150, 0}, {{0.0, 10.0, std::numbers::pi / 20}});
  const Eigen::Vector2d q = quarter.offset_at({1000, 0}, 30.0);
  EXPECT_NEAR(q.x(), 0.0, 1e-9);
  EXPECT_NEAR(q.y(), 1000.0, 1e-9);
}

// The local FHOCP in the path frame equals one built in the world frame whose offsets and slot
// are turned by hand at every node (the data a user could write down without the option).
TEST(PathFrame, LocalCostIsTheCostWithTheOffsetsTurnedByHand) {
  std::mt19937_64 rng(3);
  for (CentroidTerm term : {CentroidTerm::kPaper, CentroidTerm::kSlot}) {
    Scenario s = turning_example1(OffsetsFrame::kPath);
    s.centroid_term = term;
    std::vector<AgentEstimate> estimates = initial_estimates(s);
    for (AgentEstimate& e : estimates)
      e.controls = random_plan(s.timing.intervals(), s.limits, rng);
    const double t_c = 4.0;  // inside the turn: every node has its own rotation
    const LocalFhocpData d = local_fhocp_data(s, 1, t_c, estimates, {0.0, 0.0});
    ASSERT_EQ(d.offset_rotation.size(), static_cast<std::size_t>(d.num_nodes()));
    const LocalFhocp turned(d);
    // By hand: (21)'s formation and centroid terms over the predicted positions, the offsets
    // and the slot turned by each node's angle, integrated by the trapezoid rule.
    const Vector x = random_plan(d.intervals, d.limits, rng);
    const std::vector<Eigen::Vector2d> p =
        node_positions(d.state, x.data(), d.intervals, d.delta, d.substeps);
    const double h = d.delta / d.substeps;
    double formation = 0.0, centroid = 0.0;
    for (int n = 0; n < d.num_nodes(); ++n) {
      const double w = (n == 0 || n == d.num_nodes() - 1) ? h / 2 : h;
      const double angle = 0.05 * (t_c + n * h - 2.0);
      const Eigen::Vector2d c(std::cos(angle), std::sin(angle));
      for (std::size_t j = 0; j < d.neighbor_offsets.size(); ++j) {
        formation +=
            w * d.weights.alpha *
            (p[n] - d.neighbor_positions[j][n] - rotated(c, d.neighbor_offsets[j])).squaredNorm();
      }
      if (term == CentroidTerm::kSlot) {
        centroid += w * d.weights.beta * (p[n] - d.reference[n] - rotated(c, d.slot)).squaredNorm();
      } else {
        centroid += w * d.weights.beta *
                    ((p[n] + d.others_sum[n]) / d.num_agents - d.reference[n]).squaredNorm();
      }
    }
    const LocalCostTerms terms = turned.cost_terms(x);
    EXPECT_NEAR(terms.formation, formation, 1e-9 * formation) << to_string(term);
    EXPECT_NEAR(terms.centroid, centroid, 1e-9 * (1 + centroid)) << to_string(term);
    // The world frame differs (the turn is under way), so the option does something.
    Scenario w = s;
    w.offsets_frame = OffsetsFrame::kWorld;
    const LocalFhocp world(local_fhocp_data(w, 1, t_c, estimates, {0.0, 0.0}));
    EXPECT_GT(std::abs(world.cost(x) - turned.cost(x)), 1e-3 * turned.cost(x));
    // Exact gradient, batch bit for bit.
    Vector g(turned.dimension());
    EXPECT_EQ(turned.cost_and_gradient(x, g), turned.cost(x));
    const Vector fd = central_difference_gradient(turned, x);
    EXPECT_LE((g - fd).cwiseAbs().maxCoeff() / fd.cwiseAbs().maxCoeff(), 1e-6);
    Eigen::MatrixXd points(x.size(), 5);
    for (int k = 0; k < 5; ++k) points.col(k) = random_plan(d.intervals, d.limits, rng);
    Vector batch(5);
    turned.cost_batch(points, batch);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(batch[k], turned.cost(points.col(k)));
    // The FHOCP file keeps the rotation.
    const LocalFhocpData back = local_fhocp_data_from_json(to_json(d), "problem");
    EXPECT_EQ(LocalFhocp(back).cost(x), turned.cost(x));
  }
}

TEST(PathFrame, WorldFrameBuildsTheSameProblemAsBefore) {
  std::mt19937_64 rng(4);
  const Scenario s = turning_example1(OffsetsFrame::kWorld);
  std::vector<AgentEstimate> estimates = initial_estimates(s);
  const LocalFhocpData d = local_fhocp_data(s, 0, 4.0, estimates, {0.0, 0.0});
  EXPECT_TRUE(d.offset_rotation.empty());
  EXPECT_FALSE(to_json(d).contains("offset_rotation"));
  // An explicit identity rotation costs exactly the same.
  LocalFhocpData identity = d;
  identity.offset_rotation.assign(static_cast<std::size_t>(d.num_nodes()), {1.0, 0.0});
  const Vector x = random_plan(d.intervals, d.limits, rng);
  EXPECT_EQ(LocalFhocp(identity).cost(x), LocalFhocp(d).cost(x));
  // A rotation that is not one is refused in a file.
  nlohmann::json file = to_json(identity);
  file["offset_rotation"][3] = {1.0, 0.5};
  EXPECT_THROW(local_fhocp_data_from_json(file, "problem"), InputError);
}

TEST(PathFrame, CentralCostChargesTheTurnedOffsets) {
  std::mt19937_64 rng(5);
  const Scenario s = turning_example1(OffsetsFrame::kPath);
  std::vector<UnicycleState<double>> states;
  for (const AgentSpec& a : s.agents) states.push_back(a.initial_state);
  const double t_c = 6.0;
  const CentralFhocpData d = central_fhocp_data(s, t_c, states);
  const CentralFhocp turned(d);
  // By hand: the formation term of (16) with each edge's offset turned at each node.
  CentralFhocpData no_formation = d;
  no_formation.weights.alpha = 0.0;
  Vector x(turned.dimension());
  for (int i = 0; i < s.num_agents(); ++i) {
    x.segment(i * turned.block_size(), turned.block_size()) =
        random_plan(d.intervals, d.limits, rng);
  }
  double formation = 0.0;
  const double h = d.delta / d.substeps;
  std::vector<std::vector<Eigen::Vector2d>> p;
  for (int i = 0; i < s.num_agents(); ++i) {
    p.push_back(node_positions(states[i], x.data() + i * turned.block_size(), d.intervals, d.delta,
                               d.substeps));
  }
  for (int n = 0; n < d.num_nodes(); ++n) {
    const double w = (n == 0 || n == d.num_nodes() - 1) ? h / 2 : h;
    const double angle = 0.05 * (t_c + n * h - 2.0);
    const Eigen::Vector2d c(std::cos(angle), std::sin(angle));
    for (std::size_t e = 0; e < d.edges.size(); ++e) {
      const auto [i, j] = d.edges[e];
      formation +=
          w * d.weights.alpha * (p[i][n] - p[j][n] - rotated(c, d.edge_offsets[e])).squaredNorm();
    }
  }
  const double expected = CentralFhocp(no_formation).cost(x) + formation;
  EXPECT_NEAR(turned.cost(x), expected, 1e-10 * expected);
  Vector g(x.size());
  EXPECT_NEAR(turned.cost_and_gradient(x, g), turned.cost(x), 1e-9 * turned.cost(x));
  for (int i : {0, 5, 17, 40}) {
    const double step = 1e-6 * (turned.upper()[i] - turned.lower()[i]);
    Vector xp = x, xm = x;
    xp[i] += step;
    xm[i] -= step;
    const double fd = (turned.cost(xp) - turned.cost(xm)) / (2 * step);
    EXPECT_NEAR(g[i], fd, 1e-5 * (1 + std::abs(fd))) << i;
  }
}

TEST(PathFrame, ScenarioFieldReadsWritesAndRefusesUnknownNames) {
  nlohmann::json doc =
      read_json_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-1.json");
  EXPECT_EQ(scenario_from_json(doc).offsets_frame, OffsetsFrame::kWorld);
  doc["offsets_frame"] = "path";
  const Scenario s = scenario_from_json(doc);
  EXPECT_EQ(s.offsets_frame, OffsetsFrame::kPath);
  EXPECT_EQ(to_json(s).at("offsets_frame"), "path");
  EXPECT_EQ(scenario_from_json(to_json(s)).offsets_frame, OffsetsFrame::kPath);
  doc["offsets_frame"] = "pth";
  try {
    scenario_from_json(doc);
    ADD_FAILURE() << "accepted offsets_frame \"pth\"";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "offsets_frame");
    EXPECT_NE(std::string(e.what()).find("did you mean \"path\"?"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace etdmpc::problems
