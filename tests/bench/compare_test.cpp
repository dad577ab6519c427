// The backend comparison driver (`etdmpc compare`): spec checking, the measurements' arithmetic,
// and the honesty rules (gaps against the best feasible point known, improvements reported and
// written back only on request).
#include "bench/compare.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <unistd.h>

#include "common/input_error.hpp"
#include "common/json_reader.hpp"
#include "problems/fhocp_file.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kLibrary = std::string(ETDMPC_SOURCE_DIR) + "/data/fhocp";

// A study folder with a spec and a copy of two library problems.
class CompareStudy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("etdmpc-compare-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "fhocp");
    const auto files = problems::fhocp_files_in(kLibrary);
    ASSERT_GE(files.size(), 30u);
    for (const std::string& name : {files.front(), files.back()}) {
      fs::copy_file(name, dir_ / "fhocp" / fs::path(name).filename());
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write_spec(const json& spec) {
    const std::string file = (dir_ / "spec.json").string();
    std::ofstream(file) << spec.dump();
    return file;
  }

  static json small_spec() {
    return {{"name", "test"},
            {"problems", "fhocp"},
            {"seeds", 2},
            {"budget", {{"evaluations", 400}}},
            {"backends",
             json::array({{{"label", "pso"},
                           {"solver", {{"backend", "pso"}, {"particles", 20}, {"iterations", 20}}}},
                          {{"label", "slsqp"},
                           {"solver", {{"backend", "nlopt"}, {"algorithm", "LD_SLSQP"}}}}})}};
  }

  std::string error_path(const json& spec) {
    try {
      read_compare_spec(write_spec(spec));
    } catch (const InputError& e) {
      return e.path();
    }
    return "no error";
  }

  fs::path dir_;
};

TEST_F(CompareStudy, ResultHasEveryMeasureAndHonestGaps) {
  const CompareSpec spec = read_compare_spec(write_spec(small_spec()));
  CompareOptions options;
  options.closed_loop = false;
  const json result = run_compare(spec, options);
  ASSERT_EQ(result.at("backends").size(), 2u);
  ASSERT_EQ(result.at("problems").size(), 2u);
  for (const json& b : result.at("backends")) {
    EXPECT_EQ(b.at("solver").at("budget").at("evaluations"), 400);
    for (const json& p : b.at("problems")) {
      // The reference is the best feasible cost known, so no gap is negative.
      EXPECT_GE(p.at("median_gap").get<double>(), 0.0);
      EXPECT_LE(p.at("reference_cost").get<double>(), p.at("best_cost").get<double>());
      EXPECT_LE(p.at("median_evaluations").get<double>(), 400.0);
      EXPECT_LE(p.at("seconds_p50").get<double>(), p.at("seconds_p95").get<double>());
      EXPECT_LE(p.at("seconds_p95").get<double>(), p.at("seconds_p99").get<double>());
      const json& ert = p.at("runtime_to_target");
      ASSERT_EQ(ert.size(), 3u);
      // A looser target is reached no later than a tighter one.
      for (std::size_t k = 0; k + 1 < ert.size(); ++k) {
        EXPECT_GE(ert[k].at("reached").get<int>(), ert[k + 1].at("reached").get<int>());
      }
    }
  }
  // Improvements over the library are listed with the point, and equal the reference.
  for (const json& e : result.at("improved_best_known")) {
    EXPECT_LT(e.at("cost").get<double>(), e.at("library_best_known").get<double>());
    EXPECT_EQ(e.at("x").size(), 16u);
  }
  const std::string table = format_compare_tables(result);
  EXPECT_NE(table.find("| pso |"), std::string::npos);
  EXPECT_NE(table.find("| slsqp |"), std::string::npos);
}

TEST_F(CompareStudy, NormalisedGapIsTheShareOfTheImprovableCostLeftAndSuccessMeasuresIt) {
  const json result =
      run_compare(read_compare_spec(write_spec(small_spec())), {1, false, {}, nullptr});
  EXPECT_EQ(result.at("gap"), "normalised");
  const json& problems = result.at("problems");
  for (const json& b : result.at("backends")) {
    int successes = 0, runs = 0;
    for (std::size_t p = 0; p < problems.size(); ++p) {
      const double reference = problems[p].at("reference_cost");
      const double start = problems[p].at("start_cost");
      ASSERT_TRUE(problems[p].at("normalised_gap_defined").get<bool>());
      for (const json& run : b.at("problems")[p].at("runs")) {
        ++runs;
        if (run.at("cost").is_null() || run.at("gap").is_null()) continue;
        const double cost = run.at("cost");
        EXPECT_DOUBLE_EQ(run.at("normalised_gap").get<double>(),
                         (cost - reference) / (start - reference));
        successes += (cost - reference) / (start - reference) <= 1e-4;
      }
    }
    EXPECT_DOUBLE_EQ(b.at("summary").at("success_rate").get<double>(),
                     static_cast<double>(successes) / runs)
        << b.at("label");
  }
  EXPECT_NE(format_compare_tables(result).find("success: feasible and norm. gap <= 0.0001"),
            std::string::npos);

  json relative = small_spec();
  relative["gap"] = "relative";
  const json old = run_compare(read_compare_spec(write_spec(relative)), {1, false, {}, nullptr});
  EXPECT_EQ(old.at("gap"), "relative");
  EXPECT_NE(format_compare_tables(old).find("success: feasible and gap <= 0.0001"),
            std::string::npos);
  relative["gap"] = "share";
  EXPECT_EQ(error_path(relative), (dir_ / "spec.json").string() + ".gap");
}

TEST_F(CompareStudy, TimingTiersAndClaimsFollowTheRuns) {
  const json result =
      run_compare(read_compare_spec(write_spec(small_spec())), {1, false, {}, nullptr});
  const json& timing = result.at("timing");
  EXPECT_EQ(timing.at("tiers"), json({1e-3, 1e-6, 1e-9}));
  EXPECT_EQ(timing.at("evaluation_limit"), 400.0);  // the budget
  EXPECT_EQ(timing.at("time_limit_from"), "longest run");
  const double limit = timing.at("time_limit_seconds").get<double>();
  for (const json& b : result.at("backends")) {
    const json& means = b.at("summary").at("shifted_geometric_mean");
    ASSERT_EQ(means.size(), 3u);
    std::map<std::string, std::pair<int, int>> claims;  // claim -> runs, succeeded
    for (std::size_t t = 0; t < 3; ++t) {
      const double tier = timing.at("tiers")[t].get<double>();
      double log_seconds = 0.0, log_evaluations = 0.0;
      int solved = 0, runs = 0;
      for (const json& p : b.at("problems")) {
        for (const json& run : p.at("runs")) {
          EXPECT_LE(run.at("seconds").get<double>(), limit);
          // The default measure: the normalised gap (defined on every library problem).
          const bool ok =
              !run.at("normalised_gap").is_null() && run.at("normalised_gap").get<double>() <= tier;
          solved += ok;
          ++runs;
          log_seconds += std::log((ok ? run.at("seconds").get<double>() : limit) + 10.0);
          log_evaluations += std::log((ok ? run.at("evaluations").get<double>() : 400.0) + 10.0);
          if (t == 0) {
            const std::string status = run.at("status");
            const std::string expected = status == "converged" || status == "target_reached"
                                             ? "success"
                                         : status == "infeasible" || status == "failed" ? "failure"
                                                                                        : "budget";
            EXPECT_EQ(run.at("claim"), expected);
            auto& c = claims[expected];
            ++c.first;
            c.second += !run.at("returned_normalised_gap").is_null() &&
                        run.at("returned_normalised_gap").get<double>() <=
                            result.at("success_gap").get<double>();
          }
        }
      }
      EXPECT_EQ(means[t].at("solved"), solved);
      EXPECT_EQ(means[t].at("runs"), runs);
      EXPECT_NEAR(means[t].at("seconds").get<double>(), std::exp(log_seconds / runs) - 10.0, 1e-12);
      EXPECT_NEAR(means[t].at("evaluations").get<double>(), std::exp(log_evaluations / runs) - 10.0,
                  1e-9);
    }
    for (const std::string claim : {"success", "budget", "failure"}) {
      const json& c = b.at("summary").at("claims").at(claim);
      EXPECT_EQ(c.at("runs").get<int>(), claims[claim].first) << claim;
      EXPECT_EQ(c.at("succeeded").get<int>(), claims[claim].second) << claim;
    }
  }
  // The best backend of a tier is 1 relative to itself.
  for (std::size_t t = 0; t < 3; ++t) {
    double best = 1e300;
    for (const json& b : result.at("backends")) {
      best = std::min(
          best,
          b.at("summary").at("shifted_geometric_mean")[t].at("evaluations_relative").get<double>());
    }
    EXPECT_DOUBLE_EQ(best, 1.0);
  }
}

TEST_F(CompareStudy, ProblemsMayBeFilesFoldersAndGlobPatterns) {
  const std::string spec_file = (dir_ / "spec.json").string();
  const auto files = [&](const json& problems) {
    json spec = small_spec();
    spec["problems"] = problems;
    return read_compare_spec(write_spec(spec)).problem_files;
  };
  const auto all = problems::fhocp_files_in((dir_ / "fhocp").string());
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(files(json::array({"fhocp/paper-example-1-*.json"})), std::vector<std::string>{all[0]});
  // A folder, a pattern and a file naming the same problems: each once, sorted.
  EXPECT_EQ(files(json::array({"fhocp/*.json", "fhocp", all[1]})), all);
  EXPECT_EQ(files(json::array({fs::path(all[1]).lexically_relative(dir_).string()})),
            std::vector<std::string>{all[1]});
  json spec = small_spec();
  spec["problems"] = json::array({"fhocp", "fhocp/nothing-*.json"});
  try {
    read_compare_spec(write_spec(spec));
    ADD_FAILURE() << "a pattern that matches nothing was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), spec_file + ".problems[1]");
    EXPECT_NE(e.reason().find((dir_ / "fhocp/nothing-*.json").string()), std::string::npos)
        << e.reason();
  }
  spec["problems"] = json::array({"fhocp/missing.json"});
  EXPECT_EQ(error_path(spec), spec_file + ".problems[0]");
  spec["problems"] = json::array();
  EXPECT_EQ(error_path(spec), spec_file + ".problems");
  spec["problems"] = 5;
  EXPECT_EQ(error_path(spec), spec_file + ".problems");
}

TEST_F(CompareStudy, UpdateBestKnownWritesTheImprovedPointAndItsExactCost) {
  // Make the first problem's best known artificially bad, so the study must improve it.
  const std::string file = problems::fhocp_files_in((dir_ / "fhocp").string()).front();
  problems::FhocpFile f = problems::read_fhocp_file(file);
  f.best_known.x = f.start;
  f.best_known.cost = problems::LocalFhocp(f.data).cost(f.start) + 1e9;  // a wrong, high claim
  std::ofstream(file) << problems::to_json(f).dump();
  const json result =
      run_compare(read_compare_spec(write_spec(small_spec())), {1, false, {}, nullptr});
  ASSERT_FALSE(result.at("improved_best_known").empty());
  EXPECT_GE(update_best_known(result), 1);
  const problems::FhocpFile updated = problems::read_fhocp_file(file);
  EXPECT_LT(updated.best_known.cost, f.best_known.cost);
  EXPECT_EQ(problems::LocalFhocp(updated.data).cost(updated.best_known.x), updated.best_known.cost);
  EXPECT_NE(updated.best_known.found_by.find("etdmpc compare test"), std::string::npos);
}

TEST_F(CompareStudy, BadSpecsNameTheField) {
  json spec = small_spec();
  spec.erase("budget");
  EXPECT_EQ(error_path(spec), (dir_ / "spec.json").string() + ".budget");
  spec = small_spec();
  spec["backends"][1]["solver"]["budget"] = {{"evaluations", 10}};
  EXPECT_EQ(error_path(spec), (dir_ / "spec.json").string() + ".backends[1].solver.budget");
  spec = small_spec();
  spec["backends"][1]["solver"]["algorithm"] = "LD_SLSQPP";
  EXPECT_EQ(error_path(spec), (dir_ / "spec.json").string() + ".backends[1].solver.algorithm");
  spec = small_spec();
  spec["backends"][1]["label"] = "pso";
  EXPECT_EQ(error_path(spec), (dir_ / "spec.json").string() + ".backends[1].label");
  spec = small_spec();
  spec["closed_loop"] = {{"runs", json::array()}, {"backends", {"nope"}}};
  EXPECT_EQ(error_path(spec), (dir_ / "spec.json").string() + ".closed_loop.backends[0]");
  spec["closed_loop"]["backends"] = {"pso", "slsq"};
  try {
    read_compare_spec(write_spec(spec));
    ADD_FAILURE() << "an unknown closed-loop backend label was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), (dir_ / "spec.json").string() + ".closed_loop.backends[1]");
    EXPECT_EQ(e.reason(),
              "unknown backend label \"slsq\"; did you mean \"slsqp\"? (known: pso, slsqp)");
  }
  // A path the spec gives: the error sits at the spec's field and names the path resolved
  // against the spec's folder.
  spec = small_spec();
  spec["problems"] = "missing-folder";
  EXPECT_EQ(error_path(spec), (dir_ / "spec.json").string() + ".problems");
  spec = small_spec();
  spec["targets"] = {1e-2, -1};
  EXPECT_EQ(error_path(spec), (dir_ / "spec.json").string() + ".targets[1]");
}

}  // namespace
}  // namespace etdmpc::bench
