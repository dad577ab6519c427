// The solver registry: backend names, suggestions, and PSO specs read through it.
#include "solvers/registry.hpp"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "common/did_you_mean.hpp"
#include "common/input_error.hpp"
#include "solvers/pso/pso_solver.hpp"
#include "tests/solvers/test_problems.hpp"

namespace etdmpc::solvers {
namespace {

/// The InputError that make_solver(spec) throws; fails the test if it throws none.
InputError make_solver_error(const nlohmann::json& spec) {
  try {
    make_solver(spec);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for " << spec.dump();
  return InputError("", "");
}

TEST(RegistryTest, PsoIsRegisteredAndTheDefault) {
  const auto names = solver_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "pso"), names.end());
  const auto solver = make_solver({{"backend", "pso"}});
  ASSERT_NE(solver, nullptr);
  EXPECT_EQ(solver->name(), "pso");
  EXPECT_EQ(solver->settings(), PsoSettings{}.to_json());
  EXPECT_EQ(make_solver(default_solver_spec())->name(), "pso");
}

TEST(RegistryTest, PsoSpecIsReadAndTheSolverSolves) {
  const auto solver = make_solver({{"backend", "pso"}, {"particles", 8}, {"iterations", 3}});
  const auto* pso = dynamic_cast<const PsoSolver*>(solver.get());
  ASSERT_NE(pso, nullptr);
  EXPECT_EQ(pso->pso_settings().particles, 8);
  EXPECT_EQ(pso->pso_settings().iterations, 3);
  const Result r = solver->solve(test_problems::Sphere(), SolveRequest{});
  EXPECT_EQ(r.status, Status::kMaxIterations);
  EXPECT_EQ(r.evaluations, 24);
}

TEST(RegistryTest, AnAddedBackendIsBuiltByNameUntilRemoved) {
  std::string seen_path;
  register_backend("mine", [&](const nlohmann::json& spec, const std::string& path) {
    seen_path = path;
    return make_solver(
        {{"backend", "pso"}, {"particles", spec.value("particles", 4)}, {"iterations", 2}});
  });
  auto names = solver_names();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_NE(std::find(names.begin(), names.end(), "mine"), names.end());
  const auto solver = make_solver({{"backend", "mine"}, {"particles", 5}}, "spec.solver");
  EXPECT_EQ(seen_path, "spec.solver");
  EXPECT_EQ(solver->solve(test_problems::Sphere(), SolveRequest{}).evaluations, 10);

  EXPECT_TRUE(unregister_backend("mine"));
  EXPECT_FALSE(unregister_backend("mine"));
  names = solver_names();
  EXPECT_EQ(std::find(names.begin(), names.end(), "mine"), names.end());
  EXPECT_EQ(make_solver_error({{"backend", "mine"}}).path(), "solver.backend");
}

TEST(RegistryTest, BuiltInNamesCannotBeReplaced) {
  const auto factory = [](const nlohmann::json&, const std::string&) {
    return make_solver({{"backend", "pso"}});
  };
  EXPECT_THROW(register_backend("pso", factory), std::invalid_argument);
  EXPECT_THROW(register_backend("", factory), std::invalid_argument);
  EXPECT_THROW(register_backend("empty", BackendFactory{}), std::invalid_argument);
  EXPECT_EQ(make_solver({{"backend", "pso"}})->name(), "pso");
}

TEST(RegistryTest, UnknownBackendSuggestsTheNearest) {
  const InputError e = make_solver_error({{"backend", "psoo"}});
  EXPECT_EQ(e.path(), "solver.backend");
  EXPECT_EQ(std::string(e.what()),
            "solver.backend: unknown backend \"psoo\"; did you mean \"pso\"? (known: " +
                name_list(solver_names()) + ")");
}

TEST(RegistryTest, UnknownPsoFieldNamesItsPathAndSuggestsTheField) {
  const InputError e = make_solver_error({{"backend", "pso"}, {"particels", 40}});
  EXPECT_EQ(e.path(), "solver.particels");
  EXPECT_NE(std::string(e.what()).find("did you mean \"particles\""), std::string::npos)
      << e.what();
}

TEST(RegistryTest, BadPsoValueNamesItsPath) {
  EXPECT_EQ(make_solver_error({{"backend", "pso"}, {"particles", 0}}).path(), "solver.particles");
  EXPECT_EQ(make_solver_error({{"backend", "pso"}, {"budget", {{"seconds", -1}}}}).path(),
            "solver.budget.seconds");
  // The path given to make_solver is the prefix.
  try {
    make_solver({{"backend", "pso"}, {"inertia", "high"}}, "agents[2].solver");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "agents[2].solver.inertia");
  }
}

TEST(RegistryTest, MalformedSpecs) {
  EXPECT_EQ(make_solver_error({{"particles", 40}}).path(), "solver.backend");
  EXPECT_EQ(make_solver_error({{"backend", 3}}).path(), "solver.backend");
  EXPECT_EQ(make_solver_error(nlohmann::json::array()).path(), "solver");
}

TEST(RegistryTest, SettingsRoundTripThroughTheRegistry) {
  const nlohmann::json spec = {{"backend", "pso"},
                               {"particles", 25},
                               {"iterations", 60},
                               {"inertia", 0.8},
                               {"inertia_end", 0.3},
                               {"cognitive", 2.0},
                               {"social", 1.0},
                               {"equality_penalty", 10.0},
                               {"budget", {{"evaluations", 1000}, {"target", 1e-8}}}};
  const auto solver = make_solver(spec);
  const nlohmann::json resolved = solver->settings();
  EXPECT_EQ(resolved["particles"], 25);
  EXPECT_EQ(resolved["budget"]["evaluations"], 1000);
  EXPECT_EQ(resolved["budget"]["seconds"], 0.0);  // default filled in
  const auto again = make_solver(resolved);
  EXPECT_EQ(again->settings(), resolved);
}

}  // namespace
}  // namespace etdmpc::solvers
