// The budget checks every backend shares, and how every spec reads them.
#include "solvers/budget.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "solvers/registry.hpp"
#include "solvers/solver.hpp"

namespace etdmpc::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(BudgetTest, DefaultsAndEveryLegalLimitAreValid) {
  EXPECT_EQ(Budget{}.validation_error(), "");
  const Budget limited{4000, 100, 0.5, -3.0};
  EXPECT_EQ(limited.validation_error(), "");
  EXPECT_FALSE(limited.first_invalid().has_value());
}

TEST(BudgetTest, EachBrokenRuleNamesItsField) {
  const auto field = [](const Budget& b) {
    return b.first_invalid().value_or(SettingError{}).field;
  };
  Budget b;
  b.max_evaluations = -1;
  EXPECT_EQ(field(b), "budget.evaluations");
  EXPECT_EQ(b.validation_error().rfind("budget.evaluations: expected", 0), 0u)
      << b.validation_error();
  b = Budget{};
  b.max_iterations = -2;
  EXPECT_EQ(field(b), "budget.iterations");
  for (const double seconds : {-1.0, kInf, std::nan("")}) {
    b = Budget{};
    b.max_seconds = seconds;
    EXPECT_EQ(field(b), "budget.seconds") << seconds;
  }
  for (const double target : {kInf, std::nan("")}) {
    b = Budget{};
    b.target_cost = target;
    EXPECT_EQ(field(b), "budget.target") << target;
  }
}

TEST(BudgetTest, EveryBackendRefusesTheSharedRulesAtTheSamePath) {
  // read_budget and every backend's own validation use the same checks: a negative limit is
  // refused at "<path>.budget.<field>" whatever the backend.
  for (const std::string& backend : solver_names()) {
    SCOPED_TRACE(backend);
    for (const auto& [key, value] : {std::pair<const char*, double>{"evaluations", -1.0},
                                     {"iterations", -1.0},
                                     {"seconds", -1.0}}) {
      const nlohmann::json spec = {{"backend", backend}, {"budget", {{key, value}}}};
      try {
        make_solver(spec, "solver");
        ADD_FAILURE() << "no InputError for " << spec.dump();
      } catch (const InputError& e) {
        EXPECT_EQ(e.path(), std::string("solver.budget.") + key) << e.what();
      }
    }
  }
}

TEST(BudgetTest, SpentTextNamesTheLimit) {
  const Budget b{4000, 0, 0.5, -1.25};
  EXPECT_EQ(b.spent_text(Status::kMaxEvaluations), "evaluation budget 4000 spent");
  EXPECT_EQ(b.spent_text(Status::kMaxTime), "time budget 0.5 s spent");
  EXPECT_EQ(b.spent_text(Status::kTargetReached), "target -1.25 reached");
  EXPECT_EQ(b.spent_text(Status::kConverged), "");
}

}  // namespace
}  // namespace etdmpc::solvers
