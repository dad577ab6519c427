// Capture of the loop's local FHOCPs (`etdmpc run --capture`) and the etdmpc.fhocp/1 format:
// a rebuilt problem must be the same problem, bit for bit.
#include "mpc/fhocp_capture.hpp"

#include <filesystem>
#include <mutex>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "common/json_path.hpp"
#include "common/json_reader.hpp"
#include "mpc/run_result.hpp"

namespace etdmpc::mpc {
namespace {

using nlohmann::json;

problems::Scenario example(int number, const std::vector<std::string>& overrides) {
  json document = read_json_file(std::string(ETDMPC_SOURCE_DIR) + "/data/scenarios/paper-example-" +
                                 std::to_string(number) + ".json");
  for (const auto& o : overrides) apply_override(document, o);
  return problems::scenario_from_json(document);
}

TEST(FhocpCapture, EveryCapturedProblemRoundTripsExactly) {
  // Example 3 passes the zone, so the zones, the penalty and its weight are part of the data.
  const problems::Scenario scenario =
      example(3, {"controller=distributed", "timing.duration_s=3",
                  R"(solver={"backend":"pso","particles":8,"iterations":5})"});
  ClosedLoopOptions options = closed_loop_options(scenario);
  std::mutex mutex;
  std::vector<problems::FhocpFile> files;
  std::vector<json> data_as_solved;
  options.on_local_solve = [&](const LocalSolveEvent& e) {
    const std::lock_guard lock(mutex);
    files.push_back(capture_file(scenario, options.controller, json::object(), 1, e));
    data_as_solved.push_back(problems::to_json(e.problem.data()));
    EXPECT_EQ(e.problem.cost(e.result.x), e.result.cost);
  };
  options.threads = 2;
  fly(scenario, options);
  ASSERT_EQ(files.size(), 3u * 6u);  // 3 agents x 6 instants
  for (std::size_t k = 0; k < files.size(); ++k) {
    const json written = to_json(files[k]);
    const problems::FhocpFile back =
        problems::fhocp_file_from_json(json::parse(written.dump(1)), "capture");
    EXPECT_EQ(problems::to_json(back.data), data_as_solved[k]);
    const problems::LocalFhocp rebuilt(back.data);
    EXPECT_EQ(rebuilt.cost(back.recorded.x), files[k].recorded.cost) << files[k].name;
    EXPECT_EQ(back.recorded.x, files[k].recorded.x);
    EXPECT_EQ(back.start, files[k].start);
    EXPECT_EQ(to_json(back), written);
  }
}

TEST(FhocpCapture, CallbackWritesEveryKthInstantIntoTheFolder) {
  const problems::Scenario scenario =
      example(1, {"controller=distributed", "timing.duration_s=2",
                  R"(solver={"backend":"pso","particles":4,"iterations":2})"});
  const std::string dir = ::testing::TempDir() + "/etdmpc-capture-test";
  std::filesystem::remove_all(dir);
  ClosedLoopOptions options = closed_loop_options(scenario);
  options.on_local_solve =
      capture_callback(scenario, options.controller, json::object(), 1, dir, 2);
  fly(scenario, options);
  const std::vector<std::string> names = problems::fhocp_files_in(dir);
  ASSERT_EQ(names.size(), 3u * 2u);  // instants 0 and 2 of 0..3
  EXPECT_NE(names[0].find("paper-example-1-distributed-a1-k000.json"), std::string::npos);
  EXPECT_NE(names[1].find("-a1-k002.json"), std::string::npos);
  const problems::FhocpFile f = problems::read_fhocp_file(names[1]);
  EXPECT_EQ(f.origin.at("instant"), 2);
  EXPECT_EQ(f.origin.at("trigger"), "always");
  std::filesystem::remove_all(dir);
}

TEST(FhocpFile, BadFilesNameTheField) {
  const problems::Scenario scenario =
      example(1, {"controller=distributed", "timing.duration_s=0.5",
                  R"(solver={"backend":"pso","particles":4,"iterations":2})"});
  ClosedLoopOptions options = closed_loop_options(scenario);
  json good;
  options.on_local_solve = [&](const LocalSolveEvent& e) {
    if (e.agent == 0) good = to_json(capture_file(scenario, options.controller, {}, 1, e));
  };
  fly(scenario, options);
  ASSERT_TRUE(good.is_object());
  auto error_path = [](const json& document) {
    try {
      problems::fhocp_file_from_json(document, "f.json");
    } catch (const InputError& e) {
      return e.path();
    }
    return std::string("no error");
  };
  json d = good;
  d["schema"] = "etdmpc.fhocp/0";
  EXPECT_EQ(error_path(d), "f.json.schema");
  d = good;
  d["problem"]["others_sum"].erase(0);
  EXPECT_EQ(error_path(d), "f.json.problem.others_sum");
  d = good;
  d["best_known"]["x"][3] = 1e9;
  EXPECT_EQ(error_path(d), "f.json.best_known.x[3]");
  d = good;
  d["problem"]["substeps"] = "5";
  EXPECT_EQ(error_path(d), "f.json.problem.substeps");
  d = good;
  d["problem"]["extra"] = 1;
  EXPECT_EQ(error_path(d), "f.json.problem.extra");
}

}  // namespace
}  // namespace etdmpc::mpc
