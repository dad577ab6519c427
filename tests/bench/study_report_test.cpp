// The study reports (bench/study_report.hpp): the data a report embeds against the summary it
// is made from (every table row is a summary row, flattened, value for value), the suite's kept
// records and their links, and the page's refusals.
#include "bench/study_report.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "bench/replay_view.hpp"
#include "bench/suite.hpp"
#include "common/input_error.hpp"
#include "tests/scratch_folder_support.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class StudyReport : public test_support::ScratchFolderTest {
 protected:
  StudyReport() : ScratchFolderTest("study-report") {}

  // Two 3-UAV formations, 4 s flights judged from 2 s, a cheap PSO, one configuration varied
  // over two thresholds (a trigger study's shape) and a time-triggered one: 2 x 3 = 6 cells.
  std::string tiny_spec() {
    const json spec = {
        {"schema", "etdmpc.suite/1"},
        {"name", "tiny"},
        {"scenarios",
         {{{"generate", {{"agents", 3}, {"formation", {"line", "ring"}}, {"topology", "line"}}}}}},
        {"set",
         {{"timing.duration_s", 4},
          {"metrics", {{"steady_after_s", 2}}},
          {"solver", {{"backend", "pso"}, {"particles", 6}, {"iterations", 3}}}}},
        {"configurations",
         {{{"label", "E4"},
           {"set", {{"trigger", {{"policy", "event"}, {"conditions", {"E4", "E6"}}}}}},
           {"vary", {{"trigger.eps_o", {10, 40}}}},
           {"controllers", {"event"}}},
          {{"label", "time-triggered"}, {"controllers", {"distributed"}}}}},
        {"seeds", 1}};
    const std::string f = file("spec.json");
    std::ofstream(f) << spec.dump();
    return f;
  }
};

/// The value a flattened column names inside `row` ("a.b" -> row["a"]["b"]).
json at_dotted(const json& row, const std::string& key) {
  const json* here = &row;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = key.find('.', from);
    const std::string part = key.substr(from, dot == std::string::npos ? dot : dot - from);
    if (!here->is_object() || !here->contains(part)) return json("(absent)");
    here = &here->at(part);
    if (dot == std::string::npos) return *here;
    from = dot + 1;
  }
}

/// Every cell of `table` equals the value its column names in the matching summary row.
void expect_rows_are(const json& table, const std::vector<json>& summary_rows) {
  ASSERT_EQ(table.at("rows").size(), summary_rows.size()) << table.at("id");
  const json& columns = table.at("columns");
  for (std::size_t r = 0; r < summary_rows.size(); ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const json expected = at_dotted(summary_rows[r], columns[c].get<std::string>());
      const json got = table.at("rows")[r][c];
      EXPECT_EQ(got, expected.is_string() && expected == "(absent)" ? json(nullptr) : expected)
          << table.at("id") << " row " << r << " column " << columns[c];
    }
  }
}

TEST_F(StudyReport, FlatteningKeepsScalarsAndRangesNamesListsAndLeavesOtherListsOut) {
  const json rows = {
      {{"name", "a"},
       {"x", {{"y", 1}, {"z", "t"}}},
       {"range", {1.5, 2.5}},
       {"loops", {{{"name", "ex1"}, {"ok", true}}, {{"name", "ex2"}, {"ok", false}}}},
       {"runs", {{{"seed", 1}}, {{"seed", 2}}}}},
      {{"name", "b"}, {"extra", nullptr}}};
  const json t = table_of("t", "T", rows, {"name"});
  EXPECT_EQ(t.at("columns"),
            json({"name", "loops.ex1.ok", "loops.ex2.ok", "range", "x.y", "x.z", "extra"}));
  EXPECT_EQ(t.at("rows")[0], json({"a", true, false, {1.5, 2.5}, 1, "t", nullptr}));
  // A column a row lacks is null in it.
  EXPECT_EQ(t.at("rows")[1], json({"b", nullptr, nullptr, nullptr, nullptr, nullptr, nullptr}));
}

TEST_F(StudyReport, SuiteTablesAreTheSummarysRowsAndEachKeptRecordIsLinked) {
  const SuiteSpec spec = read_suite_spec(tiny_spec());
  ASSERT_EQ(spec.cells.size(), 6u);
  // The same suite flown without and with records: the lines agree but for the wall time.
  SuiteOptions plain;
  const auto without = run_suite(spec, file("plain.jsonl"), plain);
  SuiteOptions kept;
  kept.records = file("records");
  kept.threads = 2;
  const auto lines = run_suite(spec, file("kept.jsonl"), kept);
  ASSERT_EQ(lines.size(), without.size());
  for (const json& line : lines) {
    for (const json& other : without) {
      if (other.at("cell") != line.at("cell")) continue;
      json a = line, b = other;
      a.erase("wall_seconds");
      b.erase("wall_seconds");
      a.erase("provenance");
      b.erase("provenance");
      a["result"].erase("solver_seconds");
      b["result"].erase("solver_seconds");
      EXPECT_EQ(a, b) << "cell " << line.at("cell");
    }
  }
  const json summary = suite_summary(spec, lines);
  const json before = summary;
  const std::string summary_file = file("kept.summary.json");
  const std::string report_file = report_path(summary_file);
  EXPECT_EQ(report_file, file("kept.summary.html"));
  const json data = suite_report_data(summary, lines, summary_file, report_file, kept.records);
  EXPECT_EQ(summary, before);  // a report never changes what it reports
  EXPECT_EQ(data.at("schema"), kReportSchema);
  EXPECT_EQ(data.at("kind"), "suite");
  EXPECT_EQ(data.at("summary"), summary);
  EXPECT_EQ(data.at("source"), "kept.summary.json");

  const json& tables = data.at("tables");
  ASSERT_EQ(tables.size(), 3u);
  EXPECT_EQ(tables[0].at("id"), "overall");
  expect_rows_are(tables[0], summary.at("overall").get<std::vector<json>>());
  EXPECT_EQ(tables[1].at("id"), "families");
  std::vector<json> family_rows;
  for (const json& f : summary.at("families")) {
    for (json r : f.at("rows")) {
      r["family"] = f.at("family");
      family_rows.push_back(r);
    }
  }
  EXPECT_EQ(family_rows.size(), 2u * 3);  // 2 families x (2 varied + 1 time-triggered)
  expect_rows_are(tables[1], family_rows);
  EXPECT_EQ(tables[1].at("columns")[0], "family");

  // One run per cell, in cell order, each linked to its record's replay page.
  const json& runs = tables[2];
  EXPECT_EQ(runs.at("id"), "runs");
  ASSERT_EQ(runs.at("rows").size(), 6u);
  const json& columns = runs.at("columns");
  const auto column = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    EXPECT_NE(it, columns.end()) << name;
    return static_cast<std::size_t>(it - columns.begin());
  };
  for (std::size_t k = 0; k < 6; ++k) {
    const json& row = runs.at("rows")[k];
    EXPECT_EQ(row[column("cell")], static_cast<int>(k));
    const json* line = nullptr;
    for (const json& l : lines) {
      if (l.at("cell") == static_cast<int>(k)) line = &l;
    }
    ASSERT_NE(line, nullptr);
    EXPECT_EQ(row[column("configuration")], line->at("configuration"));
    EXPECT_EQ(row[column("pairwise_error_m.max_steady")],
              line->at("result").at("pairwise_error_m").at("max_steady"));
    EXPECT_EQ(row[column("solve_fraction")], line->at("result").at("solve_fraction"));
    const bool varied = line->contains("varied");
    EXPECT_EQ(row[column("varied.trigger.eps_o")],
              varied ? line->at("varied").at("trigger.eps_o") : json(nullptr));
    const std::string record = suite_record_file(kept.records, *line);
    EXPECT_EQ(row[column("replay")], "records/" + fs::path(record).filename().string() + ".html");
    // The record is the cell's flight: its own summary says what the line says.
    const json r = read_run_record(record);
    EXPECT_EQ(r.at("summary").at("pairwise_error_m"), line->at("result").at("pairwise_error_m"));
  }
  // None of the pages exists yet: all six are to be written; once one is, it is not.
  auto todo = replays_to_write(data, report_file);
  EXPECT_EQ(todo.size(), 6u);
  std::ofstream(todo[0] + ".html") << "page";
  todo = replays_to_write(data, report_file);
  EXPECT_EQ(todo.size(), 5u);

  // Without a records folder, or with a record gone, a run has no link.
  fs::remove(suite_record_file(kept.records, lines[0]));
  const json unlinked = suite_report_data(summary, lines, summary_file, report_file, "");
  const json partly = suite_report_data(summary, lines, summary_file, report_file, kept.records);
  int linked = 0;
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_TRUE(unlinked.at("tables")[2].at("rows")[k][column("replay")].is_null());
    linked += partly.at("tables")[2].at("rows")[k][column("replay")].is_string() ? 1 : 0;
  }
  EXPECT_EQ(linked, 5);
}

TEST_F(StudyReport, SweepTablesAreTheCellsMarkedAndEveryOtherListOfRows) {
  const json summary = {
      {"schema", "etdmpc.sweep-summary/1"},
      {"name", "s"},
      {"gap", "normalised"},
      {"cells",
       {{{"cell", 0},
         {"settings", {{"particles", 10}, {"iterations", 5}}},
         {"library", {{"median_normalised_gap", 0.5}, {"median_seconds", 0.001}}}},
        {{"cell", 1},
         {"settings", {{"particles", 20}, {"iterations", 5}}},
         {"library", {{"median_normalised_gap", 0.1}, {"median_seconds", 0.002}}}}}},
      {"pareto_front", {1}},
      {"compromise", 1},
      {"compromise_library_only", 1},
      {"loops", {{{"name", "example-1"}, {"within", 3}}}},
      {"missing_cells", json::array()}};
  const json data = sweep_report_data(summary, "x/s.summary.json");
  EXPECT_EQ(data.at("kind"), "sweep");
  EXPECT_EQ(data.at("summary"), summary);
  const json& tables = data.at("tables");
  ASSERT_EQ(tables.size(), 2u);
  const json& cells = tables[0];
  EXPECT_EQ(cells.at("columns")[1], "pareto");
  EXPECT_EQ(cells.at("columns")[2], "compromise");
  std::vector<json> marked = summary.at("cells").get<std::vector<json>>();
  marked[0]["pareto"] = false;
  marked[0]["compromise"] = "";
  marked[1]["pareto"] = true;
  marked[1]["compromise"] = "compromise (and library only)";
  expect_rows_are(cells, marked);
  EXPECT_EQ(tables[1].at("id"), "loops");
  expect_rows_are(tables[1], summary.at("loops").get<std::vector<json>>());
}

TEST_F(StudyReport, CompareTablesAreTheBackendsTheirProblemsAndTheClosedLoop) {
  const json problem_a = {{"problem", "p1"}, {"median_gap", 0.01}, {"runs", {{{"seed", 1}}}}};
  const json problem_b = {{"problem", "p1"}, {"median_gap", 0.02}, {"runs", {{{"seed", 1}}}}};
  const json result = {
      {"schema", "etdmpc.compare/1"},
      {"name", "c"},
      {"backends",
       {{{"label", "pso"}, {"summary", {{"median_gap", 0.01}}}, {"problems", {problem_a}}},
        {{"label", "cobyla"}, {"summary", {{"median_gap", 0.02}}}, {"problems", {problem_b}}}}},
      {"problems", {{{"name", "p1"}, {"dimension", 20}}}},
      {"closed_loop", {{{"run", "ex1"}, {"backend", "pso"}, {"solves", {3, 4}}}}}};
  const json data = compare_report_data(result, "c.json");
  const json& tables = data.at("tables");
  ASSERT_EQ(tables.size(), 4u);
  expect_rows_are(tables[0], {{{"label", "pso"}, {"median_gap", 0.01}},
                              {{"label", "cobyla"}, {"median_gap", 0.02}}});
  json a = problem_a, b = problem_b;
  a["backend"] = "pso";
  b["backend"] = "cobyla";
  expect_rows_are(tables[1], {a, b});
  // A problem's runs (a list of unnamed objects) are no column.
  for (const json& c : tables[1].at("columns"))
    EXPECT_NE(c.get<std::string>().rfind("runs", 0), 0u);
  expect_rows_are(tables[2], result.at("closed_loop").get<std::vector<json>>());
  expect_rows_are(tables[3], result.at("problems").get<std::vector<json>>());
}

TEST_F(StudyReport, ThePageHoldsTheDataSafelyAndOnlyAReportIsReplaced) {
  const json data = {{"schema", kReportSchema}, {"name", "</script><!--"}};
  const std::string page = report_page("<script>/*ETDMPC_REPORT_DATA*/</script>", data);
  EXPECT_EQ(page.find("</script><!--"), std::string::npos);
  const std::string inner = page.substr(8, page.size() - 8 - 9);
  EXPECT_EQ(json::parse(inner), data);
  EXPECT_THROW(report_page("<html>no marker</html>", data), std::logic_error);

  const std::string report = file("r.summary.html");
  EXPECT_NO_THROW(check_report_file(report, "--out", "fix"));  // absent
  std::ofstream(report) << std::string("<head>") + kReportGenerator + "</head>";
  EXPECT_NO_THROW(check_report_file(report, "--out", "fix"));  // a report
  std::ofstream(report) << "my notes";
  try {
    check_report_file(report, "--out", "give another --out, or --no-report");
    ADD_FAILURE() << "a file that is no report was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "--out");
    EXPECT_NE(std::string(e.what()).find("--no-report"), std::string::npos) << e.what();
  }
  EXPECT_EQ(report_path("a/b.json"), "a/b.html");
  EXPECT_EQ(report_path("a/b.jsonl"), "a/b.jsonl.html");
}

}  // namespace
}  // namespace etdmpc::bench
