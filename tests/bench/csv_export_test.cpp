// The flat CSV export: RFC 4180 quoting, the flattening rules, and each kind of file (a run
// record, a cells file, a comparison) on small hand-made documents.
#include "bench/csv_export.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "tests/input_error_support.hpp"
#include "tests/scratch_folder_support.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(CsvExport, FieldsAreQuotedAsRfc4180Says) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field(" padded"), "\" padded\"");
}

TEST(CsvExport, FlatteningAndTheHeaderUnion) {
  CsvRow a, b;
  flatten_json(json::parse(R"({"t": 0.5, "state": [1, 2], "solver": {"status": "converged"},
                              "fired": ["E1", "E4"], "cost": null, "solved": true})"),
               "", a);
  flatten_json(json::parse(R"({"t": 1, "extra": "x,y"})"), "", b);
  // Keys of an object come in the JSON library's (alphabetical) order.
  EXPECT_EQ(csv_text({a, b}),
            "cost,fired,solved,solver.status,state.0,state.1,t,extra\r\n"
            ",\"[\"\"E1\"\",\"\"E4\"\"]\",true,converged,1,2,0.5,\r\n"
            ",,,,,,1,\"x,y\"\r\n");
}

class CsvFiles : public test_support::ScratchFolderTest {
 protected:
  CsvFiles() : ScratchFolderTest("csv") {}
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = file(name);
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(CsvFiles, RunRecordGivesOneRowPerInstantAndAgent) {
  const json record = {
      {"schema", "etdmpc.run/2"},
      {"agents",
       {{{"id", 1}, {"steps", {{{"t", 0.0}, {"solved", true}}, {{"t", 0.5}, {"solved", false}}}}},
        {{"id", 2}, {"steps", {{{"t", 0.0}, {"solved", true}}, {{"t", 0.5}, {"solved", true}}}}}}}};
  const CsvExport e = export_csv(write("run.json", record.dump()));
  EXPECT_EQ(e.kind, "run");
  EXPECT_EQ(csv_text(e.rows),
            "step,agent,t,solved\r\n0,1,0.0,true\r\n0,2,0.0,true\r\n1,1,0.5,false\r\n"
            "1,2,0.5,true\r\n");
}

TEST_F(CsvFiles, CellsFileGivesOneRowPerCellInCellOrder) {
  const std::string line1 =
      R"({"schema":"etdmpc.sweep/1","spec":{"digest":"d1","name":"s"},"cell":1,"settings":{"particles":20}})";
  const std::string line0 =
      R"({"schema":"etdmpc.sweep/1","spec":{"digest":"d1","name":"s"},"cell":0,"settings":{"particles":10}})";
  const CsvExport e = export_csv(write("cells.jsonl", line1 + "\n" + line0 + "\n"));
  EXPECT_EQ(e.kind, "cells etdmpc.sweep/1");
  EXPECT_EQ(csv_text(e.rows),
            "cell,schema,settings.particles,spec.digest,spec.name\r\n"
            "0,etdmpc.sweep/1,10,d1,s\r\n1,etdmpc.sweep/1,20,d1,s\r\n");
}

TEST_F(CsvFiles, CompareGivesOneRowPerRun) {
  const json result = json::parse(R"({"schema": "etdmpc.compare/1", "targets": [0.01],
    "data_profile_tolerances": [0.1],
    "problems": [{"name": "p", "function_id": 1}],
    "backends": [{"label": "pso, fast", "problems": [{"problem": "p", "reference_cost": 2.5,
      "runs": [{"seed": 1, "status": "max_iterations", "claim": "budget", "gap": 0.0, "to_target": [{"evaluations": 40, "seconds": 0.5}],
                "to_convergence": [12]},
               {"seed": 2, "status": "failed", "claim": "failure", "gap": null, "to_target": [null], "to_convergence": [null]}]}]}]})");
  const CsvExport e = export_csv(write("cmp.json", result.dump()));
  EXPECT_EQ(e.kind, "compare");
  EXPECT_EQ(csv_text(e.rows),
            "backend,problem,function_id,seed,status,claim,reference_cost,gap,evaluations_to_0.01,"
            "seconds_to_0.01,evaluations_to_tau_0.1\r\n"
            "\"pso, fast\",p,1,1,max_iterations,budget,2.5,0.0,40,0.5,12\r\n"
            "\"pso, fast\",p,1,2,failed,failure,2.5,,,,\r\n");
}

TEST_F(CsvFiles, OtherSchemasAreRefusedNamingTheField) {
  const std::string file = write("scale.json", R"({"schema": "etdmpc.scale-result/1"})");
  try {
    export_csv(file);
    ADD_FAILURE() << "an etdmpc.scale-result/1 file was exported";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), file + ".schema");
  }
}

// Valid JSON of the wrong shape: every field the export reads by name, removed or of the wrong
// type, is an InputError naming the file and the JSON path (never the JSON library's own text).
TEST_F(CsvFiles, WrongShapesAreRefusedAtTheirJsonPath) {
  const json run = {{"schema", "etdmpc.run/2"},
                    {"agents", {{{"id", 1}, {"steps", {{{"t", 0.0}}}}}}}};
  const json compare = json::parse(R"({"schema": "etdmpc.compare/1", "targets": [0.01],
    "problems": [{"name": "p"}],
    "backends": [{"label": "b", "problems": [{"problem": "p", "reference_cost": 1,
      "runs": [{"seed": 1, "to_target": [{"evaluations": 4, "seconds": 1}]}]}]}]})");
  const auto path_of_error = [&](const json& document) {
    const std::string f = write("shape.json", document.dump());
    return test_support::error_of([&] { export_csv(f); }).path().substr(f.size());
  };
  struct Case {
    const json* document;
    json::json_pointer field;
    bool remove;  ///< else replaced by a number
    std::string path;
  };
  const std::vector<Case> cases = {
      {&run, json::json_pointer("/agents"), true, ".agents"},
      {&run, json::json_pointer("/agents"), false, ".agents"},
      {&run, json::json_pointer("/agents/0"), false, ".agents[0]"},
      {&run, json::json_pointer("/agents/0/id"), true, ".agents[0].id"},
      {&run, json::json_pointer("/agents/0/steps"), true, ".agents[0].steps"},
      {&run, json::json_pointer("/agents/0/steps/0"), false, ".agents[0].steps[0]"},
      {&compare, json::json_pointer("/problems"), true, ".problems"},
      {&compare, json::json_pointer("/problems/0/name"), false, ".problems[0].name"},
      {&compare, json::json_pointer("/targets"), true, ".targets"},
      {&compare, json::json_pointer("/backends"), true, ".backends"},
      {&compare, json::json_pointer("/backends/0/label"), true, ".backends[0].label"},
      {&compare, json::json_pointer("/backends/0/problems/0/reference_cost"), true,
       ".backends[0].problems[0].reference_cost"},
      {&compare, json::json_pointer("/backends/0/problems/0/runs"), false,
       ".backends[0].problems[0].runs"},
      {&compare, json::json_pointer("/backends/0/problems/0/runs/0/to_target/0"), false,
       ".backends[0].problems[0].runs[0].to_target[0]"},
      {&compare, json::json_pointer("/backends/0/problems/0/runs/0/to_target/0/seconds"), true,
       ".backends[0].problems[0].runs[0].to_target[0].seconds"},
  };
  for (const Case& c : cases) {
    json document = *c.document;
    if (c.remove) {
      document[c.field.parent_pointer()].erase(c.field.back());
    } else {
      document[c.field] = 5;
    }
    EXPECT_EQ(path_of_error(document), c.path) << c.field.to_string();
  }
  // and the documents as they are export
  EXPECT_EQ(export_csv(write("run-ok.json", run.dump())).rows.size(), 1u);
  EXPECT_EQ(export_csv(write("compare-ok.json", compare.dump())).rows.size(), 1u);
}

}  // namespace
}  // namespace etdmpc::bench
