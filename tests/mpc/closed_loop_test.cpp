#include "mpc/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "closed_loop_support.hpp"
#include "mpc/run_result.hpp"
#include "solvers/registry.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

using test_support::AlwaysFails;
using test_support::example1;
using test_support::without_wall_times;

const std::vector<std::string> kCheapSolver = {
    R"(solver={"backend":"pso","particles":6,"iterations":3})"};

/// Example 1 with the cheap solver, `seconds` long, under `trigger` (a policy's JSON).
problems::Scenario example1_under(const std::string& trigger, int seconds) {
  auto overrides = kCheapSolver;
  overrides.push_back("timing.duration_s=" + std::to_string(seconds));
  overrides.push_back("trigger=" + trigger);
  return example1(overrides);
}

std::vector<int> solves(const ClosedLoopResult& r) {
  std::vector<int> out;
  for (const auto& agent : r.steps) {
    int n = 0;
    for (const auto& s : agent) n += s.solved();
    out.push_back(n);
  }
  return out;
}

/// Solves per agent of the flight of `scenario` under its own options.
std::vector<int> solves_of(const problems::Scenario& scenario) {
  return solves(fly(scenario, closed_loop_options(scenario)).loop);
}

TEST(ClosedLoop, TimeTriggeredSolvesAtEveryInstant) {
  auto overrides = kCheapSolver;
  overrides.push_back("controller=distributed");
  const auto scenario = example1(overrides);
  const auto result = fly(scenario, closed_loop_options(scenario)).loop;
  // 108 s / 0.5 s = 216 update instants, each one a solve (Tables 3-4's "traditional" column).
  EXPECT_EQ(solves(result), (std::vector<int>{216, 216, 216}));
  EXPECT_EQ(result.steps[0].size(), 216u);
  EXPECT_EQ(result.steps[0][1].fired, std::vector<std::string>{"always"});
}

TEST(ClosedLoop, HorizonOnlyPolicySolvesOncePerHorizon) {
  auto overrides = kCheapSolver;
  overrides.push_back(R"(trigger={"policy":"event","conditions":["E6"]})");
  const auto scenario = example1(overrides);
  const auto result = fly(scenario, closed_loop_options(scenario)).loop;
  // E6 alone: t = 0, 4, 8, ..., 104 s: 108 / 4 = 27 solves, each plan flown to its end.
  EXPECT_EQ(solves(result), (std::vector<int>{27, 27, 27}));
  EXPECT_TRUE(result.steps[1][8].solved());
  EXPECT_EQ(result.steps[1][8].fired, std::vector<std::string>{"E6"});
  EXPECT_FALSE(result.steps[1][7].solved());
}

TEST(ClosedLoop, ShortLoopShrinksCentroidErrorTenfold) {
  const auto scenario = example1({"controller=distributed", "timing.duration_s=30",
                                  R"(solver={"backend":"pso","particles":20,"iterations":50})"});
  const auto result = fly(scenario, closed_loop_options(scenario)).loop;
  const FormationErrors errors = formation_errors(scenario, result);
  ASSERT_GT(errors.centroid.front(), 400.0);  // Table 1's centroid is ~440 m from the reference
  EXPECT_LT(errors.centroid.back(), errors.centroid.front() / 10) << errors.centroid.back();
}


TEST(ClosedLoop, SameSeedSameRecordForAnyThreadCount) {
  auto overrides = kCheapSolver;
  overrides.push_back("timing.duration_s=20");
  const auto scenario = example1(overrides);
  ClosedLoopOptions options = closed_loop_options(scenario);
  const json one = without_wall_times(run_record(fly(scenario, options)));
  const json again = without_wall_times(run_record(fly(scenario, options)));
  options.threads = 2;
  const json two = without_wall_times(run_record(fly(scenario, options)));
  EXPECT_EQ(one, again);
  EXPECT_EQ(one, two);
  // And a different seed does change it (the check above can fail).
  ClosedLoopOptions other = closed_loop_options(scenario);
  other.seed = 2;
  EXPECT_NE(one, without_wall_times(run_record(fly(scenario, other))));
}


TEST(ClosedLoop, FailingSolverLeavesTheLoopFlyingShiftedPlans) {
  const auto scenario = example1({"controller=distributed", "timing.duration_s=10"});
  ClosedLoopOptions options = closed_loop_options(scenario);
  options.make_solver = [] { return std::make_unique<AlwaysFails>(); };
  const RunResult run = fly(scenario, options);
  const ClosedLoopResult& result = run.loop;
  ASSERT_EQ(result.steps[0].size(), 20u);
  for (const auto& agent : result.steps) {
    for (const auto& s : agent) {
      EXPECT_TRUE(s.solved());
      EXPECT_EQ(s.solver_status, solvers::Status::kFailed);
      EXPECT_EQ(s.control.a, 0.0);  // the zero plan of t_0, shifted and held
      EXPECT_EQ(s.control.omega, 0.0);
    }
  }
  // The plant kept flying: straight lines at the initial airspeed.
  const auto& last = result.steps[0].back();
  EXPECT_NEAR(last.state.v, scenario.agents[0].initial_state.v, 1e-12);
  EXPECT_GT(std::hypot(last.state.px - scenario.agents[0].initial_state.px,
                       last.state.py - scenario.agents[0].initial_state.py),
            1000.0);
  EXPECT_EQ(run.summary.failed_solves, 60);
}

TEST(ClosedLoop, SteppedByHandEqualsFly) {
  auto overrides = kCheapSolver;
  overrides.push_back("timing.duration_s=10");
  const auto scenario = example1(overrides);
  const ClosedLoopOptions options = closed_loop_options(scenario);
  ClosedLoop loop(scenario, options);
  EXPECT_EQ(loop.instants(), 20);
  int steps = 0;
  while (!loop.done()) {
    EXPECT_EQ(loop.instant(), steps);
    EXPECT_DOUBLE_EQ(loop.time(), 0.5 * steps);
    loop.step();
    ++steps;
    EXPECT_EQ(loop.steps()[0].size(), static_cast<std::size_t>(steps));
  }
  EXPECT_EQ(steps, 20);
  EXPECT_THROW(loop.step(), std::logic_error);
  EXPECT_EQ(without_wall_times(run_record(finish(std::move(loop)))),
            without_wall_times(run_record(fly(scenario, options))));
}

TEST(ClosedLoop, BetweenStepsTheComingInstantIsOpenToRead) {
  // Example 1's event trigger, stepped to t = 20 s: the context and problem the loop exposes are
  // the ones it then decides with, and the state it exposes is the one it then records.
  auto overrides = kCheapSolver;
  overrides.push_back("timing.duration_s=25");
  const auto scenario = example1(overrides);
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  const TriggerPolicy policy = TriggerPolicy::from_json(scenario.trigger);
  int solved = 0, held = 0;
  for (int c = 0; c < 40; ++c) loop.step();
  for (int c = 40; c < 50; ++c) {
    std::vector<TriggerContext> contexts;
    std::vector<double> predicted;
    for (int i = 0; i < 3; ++i) {
      contexts.push_back(loop.trigger_context(i));
      const Eigen::VectorXd plan = shift_and_hold(loop.flight().plans[i], loop.time(), 0.5);
      predicted.push_back(loop.local_problem(i).cost(plan));
    }
    const auto states = loop.flight().states;
    loop.step();
    for (int i = 0; i < 3; ++i) {
      const StepRecord& rec = loop.steps()[i][c];
      EXPECT_EQ(rec.state.px, states[i].px);
      EXPECT_EQ(rec.state.py, states[i].py);
      EXPECT_EQ(contexts[i].predicted_cost, predicted[i]);
      const TriggerDecision d = policy.decide(contexts[i]);
      EXPECT_EQ(d.fired, rec.fired) << "agent " << i << " instant " << c;
      EXPECT_EQ(d.solve, rec.solved());
      if (!rec.solved()) {
        EXPECT_EQ(rec.cost, predicted[i]);  // a held plan records its cost
      }
      (rec.solved() ? solved : held) += 1;
    }
  }
  EXPECT_GT(solved, 0);  // both kinds of decision were checked
  EXPECT_GT(held, 0);
}

TEST(ClosedLoop, ContextCarriesTheAgeOfTheOldestInformation) {
  // Example 1's line topology 1 - 2 - 3 with delta = 0.5 s: UAV 1 hears of UAV 3 through UAV 2,
  // two periods late; UAV 2 hears only neighbours, one period late. Before anything has arrived
  // the knowledge is t_0's, as old as the flight.
  auto overrides = kCheapSolver;
  overrides.push_back("timing.duration_s=3");
  const auto scenario = example1(overrides);
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  const std::vector<std::vector<double>> expected = {
      {0.0, 0.0, 0.0}, {0.5, 0.5, 0.5}, {1.0, 0.5, 1.0}, {1.0, 0.5, 1.0}};
  for (int c = 0; c < 4; ++c) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(loop.trigger_context(i).oldest_information_age, expected[c][i])
          << "instant " << c << " agent " << i;
    }
    loop.step();
  }
}

TEST(ClosedLoop, PredictiveCentreWithoutLookAheadFliesAsE4) {
  // E4-ahead reads the centre the known plans fly over the horizon; at node 0 that is E4's
  // estimated centroid (same sum, same order), so with m = 0 the flights agree solve for solve.
  const auto e4 = example1_under(R"({"policy":"event","conditions":["E4","E6"],"eps_o":20})", 20);
  const auto ahead = example1_under(
      R"({"policy":"event","conditions":["E4-ahead","E6"],"eps_o":20,"lookahead_periods":0})", 20);
  const ClosedLoopResult a = fly(e4, closed_loop_options(e4)).loop;
  const ClosedLoopResult b = fly(ahead, closed_loop_options(ahead)).loop;
  ASSERT_EQ(a.steps.size(), b.steps.size());
  int e4_fired = 0;
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    ASSERT_EQ(a.steps[i].size(), b.steps[i].size());
    for (std::size_t c = 0; c < a.steps[i].size(); ++c) {
      EXPECT_EQ(a.steps[i][c].solved(), b.steps[i][c].solved()) << "agent " << i << " at " << c;
      EXPECT_EQ(a.steps[i][c].control.a, b.steps[i][c].control.a);
      EXPECT_EQ(a.steps[i][c].control.omega, b.steps[i][c].control.omega);
      e4_fired += !a.steps[i][c].fired.empty() && a.steps[i][c].fired.front() == "E4";
    }
  }
  EXPECT_GT(e4_fired, 0);  // the comparison is not vacuous
  // The context's horizon: node 0 is the estimated centroid, the reference at each node's time.
  ClosedLoop loop(ahead, closed_loop_options(ahead));
  for (int c = 0; c < 3; ++c) loop.step();
  const TriggerContext ctx = loop.trigger_context(1);
  ASSERT_EQ(ctx.centroid_ahead.size(), ctx.own_track.size());
  EXPECT_EQ(ctx.centroid_ahead[0], ctx.estimated_centroid);
  const double h = ahead.timing.substep();
  for (std::size_t n = 0; n < ctx.reference_ahead.size(); ++n) {
    EXPECT_EQ(ctx.reference_ahead[n], ahead.reference.position(ctx.t + static_cast<double>(n) * h));
  }
}

TEST(ClosedLoop, CapLetsAtMostKSolvePerInstantAndTheRestDefer) {
  const std::string paper =
      R"("policy":"event","conditions":["E3","E4","E6"],"eps_p":30,"eps_o":20)";
  const auto scenario = example1_under("{" + paper + R"(,"max_solves":1})", 30);
  ClosedLoopOptions options = closed_loop_options(scenario);
  const RunResult run = fly(scenario, options);
  const ClosedLoopResult& r = run.loop;
  int deferred = 0;
  for (std::size_t c = 1; c < r.steps[0].size(); ++c) {
    int solved = 0;
    for (const auto& agent : r.steps) {
      solved += agent[c].solved();
      if (agent[c].deferred) {
        ++deferred;
        EXPECT_FALSE(agent[c].solved());
        EXPECT_FALSE(agent[c].fired.empty());  // it asked
        EXPECT_EQ(agent[c].trigger, "");
      }
    }
    EXPECT_LE(solved, 1) << "instant " << c;
  }
  EXPECT_GT(deferred, 0);                                                    // the cap did bind
  for (const auto& agent : r.steps) EXPECT_EQ(agent[0].trigger, "initial");  // t_0: everyone
  // The choice is made on one thread in a fixed order: any thread count gives the same record.
  options.threads = 3;
  EXPECT_EQ(without_wall_times(run_record(run)),
            without_wall_times(run_record(fly(scenario, options))));
  // A cap of N is no cap.
  EXPECT_EQ(solves_of(example1_under("{" + paper + R"(,"max_solves":3})", 30)),
            solves_of(example1_under("{" + paper + "}", 30)));
}

TEST(ClosedLoop, EachAgentKeepsItsOwnTriggerMemory) {
  // E4-dyn with theta so large that eta / theta is below a nanometre is E4, solve for solve: the
  // memory is carried per agent and instant without disturbing anything else. With theta = 1 s
  // the credit eta / theta (up to eps_o / lambda / theta = 20 m) changes the flight.
  const auto a =
      solves_of(example1_under(R"({"policy":"event","conditions":["E4","E6"],"eps_o":20})", 30));
  EXPECT_EQ(
      a,
      solves_of(example1_under(
          R"({"policy":"event","conditions":["E4-dyn","E6"],"eps_o":20,"lambda":1,"theta":1e12})",
          30)));
  EXPECT_NE(
      a, solves_of(example1_under(
             R"({"policy":"event","conditions":["E4-dyn","E6"],"eps_o":20,"lambda":1,"theta":1})",
             30)));
}

TEST(ClosedLoop, TheDynamicVariableFollowsD1OnTheErrorsTheAgentSaw) {
  // Stepped by hand: before each instant read agent 1's context (its centroid error e_c) and
  // eta_c; after it, eta_{c+1} must be exp(-lambda delta) eta_c + (1 - exp(-lambda delta)) /
  // lambda (eps - e_c), and the decision must have been (D2).
  // A solver good enough for the centre to come within eps_o, so that both branches occur.
  std::vector<std::string> overrides = {
      R"(solver={"backend":"pso","particles":20,"iterations":30})", "timing.duration_s=40",
      R"(trigger={"policy":"event","conditions":["E6","E4-dyn"],"eps_o":20,"lambda":0.5,"theta":2})"};
  const auto scenario = example1(overrides);
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  loop.step();  // t_0: everyone solves, no condition is asked
  EXPECT_EQ(loop.trigger_memory(1)[1].values[0], 0.0);
  const double a = std::exp(-0.5 * 0.5);
  int fired = 0, held = 0;
  while (!loop.done()) {
    const double e = centroid_error(loop.trigger_context(1));
    const double eta = loop.trigger_memory(1)[1].values[0];
    const int c = loop.instant();
    loop.step();
    EXPECT_NEAR(loop.trigger_memory(1)[1].values[0], a * eta + (1 - a) / 0.5 * (20.0 - e), 1e-9);
    const auto& f = loop.steps()[1][c].fired;
    const bool e4_dyn = std::find(f.begin(), f.end(), "E4-dyn") != f.end();
    EXPECT_EQ(e4_dyn, eta + 2.0 * (20.0 - e) <= 0.0) << "instant " << c;
    (e4_dyn ? fired : held) += 1;
  }
  EXPECT_GT(fired, 0);  // both branches were exercised
  EXPECT_GT(held, 0);
}

TEST(ClosedLoop, SelfTriggeredSolvesAtLeastOncePerHorizon) {
  auto overrides = kCheapSolver;
  overrides.push_back(R"(trigger={"policy":"event","conditions":["ST"],"eps_p":30,"eps_o":20})");
  const auto scenario = example1(overrides);
  const ClosedLoopResult r = fly(scenario, closed_loop_options(scenario)).loop;
  for (const auto& agent : r.steps) {
    int last = 0, count = 0;
    for (std::size_t c = 1; c < agent.size(); ++c) {
      if (!agent[c].solved()) continue;
      ++count;
      EXPECT_LE(static_cast<int>(c) - last, 8) << "c " << c;  // E6's bound: Tp / delta = 8
      EXPECT_EQ(agent[c].trigger, "ST");
      last = static_cast<int>(c);
    }
    EXPECT_LE(static_cast<int>(agent.size()) - last, 8);
    EXPECT_GE(count, 26);   // at least E6-alone's 27 - 1 (t_0 not counted here)
    EXPECT_LT(count, 215);  // and it does skip instants
  }
}

TEST(ClosedLoop, DistributedIsEventWithTheTimeTriggeredPolicy) {
  auto overrides = kCheapSolver;
  overrides.push_back("timing.duration_s=5");
  overrides.push_back("controller=distributed");
  const auto distributed = example1(overrides);
  overrides.back() = "controller=event";
  overrides.push_back(R"(trigger={"policy":"always"})");
  const auto event_always = example1(overrides);
  json a = without_wall_times(run_record(fly(distributed, closed_loop_options(distributed))));
  json b = without_wall_times(run_record(fly(event_always, closed_loop_options(event_always))));
  EXPECT_EQ(a.at("controller"), "distributed");  // the record keeps the name asked for
  EXPECT_EQ(b.at("controller"), "event");
  EXPECT_EQ(a.at("trigger"), b.at("trigger"));
  EXPECT_EQ(a.at("agents"), b.at("agents"));
  EXPECT_EQ(a.at("summary"), b.at("summary"));
}

TEST(ClosedLoop, CentralizedHasNoLocalProblems) {
  auto overrides = kCheapSolver;
  overrides.push_back("controller=centralized");
  overrides.push_back("timing.duration_s=1");
  const auto scenario = example1(overrides);
  ClosedLoop loop(scenario, closed_loop_options(scenario));
  EXPECT_THROW(loop.local_problem(0), std::logic_error);
  EXPECT_THROW(loop.trigger_context(0), std::logic_error);
  loop.run();
  EXPECT_TRUE(loop.done());
  EXPECT_EQ(loop.steps()[2].size(), 2u);
  EXPECT_TRUE(loop.steps()[2][1].solved());
}

// Problem 1 has N times one local problem's variables, so by default it gets N times the
// evaluations: the PSO's iterations times N, counted on the first agent's records.
TEST(ClosedLoop, CentralizedBudgetScalesWithTheNumberOfAgents) {
  for (const char* budget : {"scaled", "same"}) {
    SCOPED_TRACE(budget);
    auto overrides = kCheapSolver;
    overrides.push_back("controller=centralized");
    overrides.push_back("timing.duration_s=1");
    overrides.push_back(std::string("centralized_budget=") + budget);
    const auto scenario = example1(overrides);
    const RunResult r = fly(scenario, closed_loop_options(scenario));
    const int factor = std::string(budget) == "scaled" ? 3 : 1;
    EXPECT_EQ(r.loop.solver_settings.at("iterations"), 3 * factor);
    EXPECT_EQ(r.loop.solver_settings.at("particles"), 6);
    for (const auto& step : r.loop.steps[0]) EXPECT_EQ(step.evaluations, 6 * 3 * factor);
    EXPECT_EQ(run_record(r).at("scenario").at("centralized_budget"), budget);
  }
  // The distributed agents keep the spec's budget.
  auto overrides = kCheapSolver;
  overrides.push_back("controller=distributed");
  overrides.push_back("timing.duration_s=1");
  const auto scenario = example1(overrides);
  EXPECT_EQ(fly(scenario, closed_loop_options(scenario)).loop.solver_settings.at("iterations"), 3);
}

TEST(ClosedLoop, RejectsUnknownController) {
  problems::Scenario scenario = example1({});
  scenario.controller = "centralised";
  try {
    closed_loop_options(scenario);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "controller");
    EXPECT_NE(std::string(e.what()).find("did you mean \"centralized\"?"), std::string::npos);
  }
}

}  // namespace
}  // namespace etdmpc::mpc
