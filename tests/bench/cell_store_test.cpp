// The studies' resumable cells file: what is on disk after appends, how a torn last line is
// found and cut off, which lines are refused (and that a refused file is left alone), shards,
// and merging shard files.
#include "bench/cell_store.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "common/input_error.hpp"
#include "tests/input_error_support.hpp"
#include "tests/scratch_folder_support.hpp"

namespace etdmpc::bench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::error_of;

constexpr const char* kSchema = "etdmpc.test-cells/1";

json line(int cell, const std::string& digest = "d1", const std::string& schema = kSchema) {
  return {{"schema", schema}, {"spec", {{"digest", digest}}}, {"cell", cell}, {"value", 10 * cell}};
}

class CellStoreTest : public test_support::ScratchFolderTest {
 protected:
  CellStoreTest() : ScratchFolderTest("cells") {}

  static void write(const std::string& path, const std::string& text) {
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream(path, std::ios::binary) << text;
  }
};

TEST_F(CellStoreTest, AppendWritesOneCompleteLinePerCellAndReadGivesThemBack) {
  const CellStore store(file("sub/cells.jsonl"), kSchema, "d1", 100);
  EXPECT_TRUE(store.read(false).empty());  // no file yet: nothing finished
  store.append(line(2));
  store.append(line(0));
  // On disk: each line's compact JSON and a newline, in the order appended (the folder created).
  EXPECT_EQ(contents(file("sub/cells.jsonl")), line(2).dump() + "\n" + line(0).dump() + "\n");
  const auto lines = store.read(false);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], line(2));
  EXPECT_EQ(lines[1], line(0));
  EXPECT_EQ(cell_index(lines[0]), 2);
}

TEST_F(CellStoreTest, ATornLastLineIsLeftOutAndCutOffOnlyWhenRepairing) {
  const std::string path = file("cells.jsonl");
  const std::string complete = line(0).dump() + "\n" + line(1).dump() + "\n";
  const std::string fragment = R"({"schema":"etdmpc.test-cells/1","ce)";  // killed mid-write
  write(path, complete + fragment);
  const CellStore store(path, kSchema, "d1", 100);
  EXPECT_EQ(store.read(false).size(), 2u);
  EXPECT_EQ(contents(path), complete + fragment);  // untouched
  EXPECT_EQ(store.read(true).size(), 2u);
  EXPECT_EQ(contents(path), complete);  // cut exactly at the end of the last complete line
  store.append(line(2));
  EXPECT_EQ(store.read(false).size(), 3u);
}

TEST_F(CellStoreTest, RefusesLinesOfAnotherSpecOrSchemaAndNamesTheLine) {
  const std::string path = file("cells.jsonl");
  auto refusal = [&](const std::string& text) {
    write(path, text);
    const InputError e = error_of([&] { CellStore(path, kSchema, "d1", 100).read(true); });
    EXPECT_EQ(contents(path), text) << "a refused file was changed";
    return e;
  };
  const std::string first = line(0).dump() + "\n";
  const std::string torn = "{\"sch";  // a torn line too: the refusal must not repair it
  InputError e = refusal(first + line(1, "d2").dump() + "\n" + torn);
  EXPECT_EQ(e.path(), path + ":2");
  EXPECT_EQ(e.reason(),
            "written by a different spec (digest d2, this spec d1); use another --out or the "
            "original spec");
  e = refusal(first + line(1, "d1", "etdmpc.other/1").dump() + "\n");
  EXPECT_EQ(e.path(), path + ":2");
  EXPECT_EQ(e.reason(), "not an etdmpc.test-cells/1 cell line");
  e = refusal("not json\n");
  EXPECT_EQ(e.path(), path + ":1");
  EXPECT_EQ(e.reason(), "not a JSON line; is this an etdmpc.test-cells/1 cells file?");
  e = refusal(first + line(0).dump() + "\n");
  EXPECT_EQ(e.path(), path + ":2");
  EXPECT_EQ(e.reason(), "cell 0 appears twice");
  // The fields the store relies on must be there, with the right types.
  for (const json& bad : {json{{"schema", kSchema}, {"cell", 1}},
                          json{{"schema", kSchema}, {"spec", {{"digest", 7}}}, {"cell", 1}},
                          json{{"schema", kSchema}, {"spec", {{"digest", "d1"}}}, {"cell", "1"}},
                          json{{"schema", kSchema}, {"spec", {{"digest", "d1"}}}, {"cell", -1}},
                          json::array({1, 2})}) {
    EXPECT_EQ(refusal(bad.dump() + "\n").reason(), "not an etdmpc.test-cells/1 cell line")
        << bad.dump();
  }
  fs::create_directories(dir_ / "folder.jsonl");
  EXPECT_EQ(
      error_of([&] { CellStore(file("folder.jsonl"), kSchema, "d1", 100).read(false); }).reason(),
      "is a folder; expected a cells file (.jsonl)");
}

TEST_F(CellStoreTest, AppendRefusesALineTheStoreCouldNotReadBack) {
  const CellStore store(file("cells.jsonl"), kSchema, "d1", 100);
  EXPECT_THROW(store.append(line(0, "d2")), std::logic_error);
  EXPECT_THROW(store.append(line(0, "d1", "etdmpc.other/1")), std::logic_error);
  EXPECT_THROW(store.append({{"schema", kSchema}, {"spec", {{"digest", "d1"}}}}), std::logic_error);
  EXPECT_FALSE(fs::exists(file("cells.jsonl")));
}

TEST_F(CellStoreTest, SpecDigestIsFnv1aOfTheCanonicalDumpWithTheStoresOffsetBasis) {
  // Worked out independently (Python, the same offset basis and prime) from the dump
  // {"grid":{"particles":[4,6]},"seeds":2}.
  const json canonical = {{"seeds", 2}, {"grid", {{"particles", {4, 6}}}}};
  EXPECT_EQ(spec_digest(canonical), "b4d6c58acb885d56");
  json other = canonical;
  other["seeds"] = 3;
  EXPECT_NE(spec_digest(other), spec_digest(canonical));
}

TEST(CellStoreShard, ParsesAndRejects) {
  EXPECT_EQ(parse_shard("2/5").index, 2);
  EXPECT_EQ(parse_shard("2/5").count, 5);
  for (const char* bad : {"5/5", "-1/3", "1", "a/b", "1/0", "1/2x", "/3", "1/"}) {
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
  }
  // K shards hold every cell exactly once.
  for (int cell = 0; cell < 10; ++cell) {
    int holders = 0;
    for (int i = 0; i < 3; ++i) holders += Shard{i, 3}.contains(cell);
    EXPECT_EQ(holders, 1) << cell;
  }
  EXPECT_TRUE((Shard{1, 3}.contains(7)));
  EXPECT_FALSE((Shard{0, 3}.contains(7)));
}

TEST_F(CellStoreTest, MergeJoinsShardsSortedByCellAndRefusesMismatches) {
  write(file("a.jsonl"), line(2).dump() + "\n" + line(0).dump() + "\n");
  write(file("b.jsonl"), line(1).dump() + "\n");
  const auto merged = merge_cell_files({file("a.jsonl"), file("b.jsonl")}, kSchema);
  ASSERT_EQ(merged.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(merged[k], line(k));

  write(file("c.jsonl"), line(3).dump() + "\n" + line(2).dump() + "\n");
  InputError e = error_of([&] { merge_cell_files({file("a.jsonl"), file("c.jsonl")}, kSchema); });
  EXPECT_EQ(e.path(), file("c.jsonl") + ":2");
  EXPECT_EQ(e.reason(), "cell 2 is also in " + file("a.jsonl") + ":1; shards must not overlap");

  write(file("d.jsonl"), line(5, "d2").dump() + "\n");
  e = error_of([&] { merge_cell_files({file("a.jsonl"), file("d.jsonl")}, kSchema); });
  EXPECT_EQ(e.path(), file("d.jsonl") + ":1");
  EXPECT_EQ(e.reason(), "from a different spec (digest d2) than " + file("a.jsonl") +
                            " (digest d1); shards of one study only");

  write(file("e.jsonl"), line(5).dump() + "\n{\"sch");
  e = error_of([&] { merge_cell_files({file("a.jsonl"), file("e.jsonl")}, kSchema); });
  EXPECT_EQ(e.path(), file("e.jsonl"));
  EXPECT_NE(e.reason().find("ends in a torn line"), std::string::npos) << e.reason();

  e = error_of([&] { merge_cell_files({file("missing.jsonl")}, kSchema); });
  EXPECT_EQ(e.path(), file("missing.jsonl"));
  EXPECT_EQ(e.reason(), "no such file");

  e = error_of([&] { merge_cell_files({file("a.jsonl")}, "etdmpc.other/1"); });
  EXPECT_EQ(e.reason(), "not an etdmpc.other/1 cell line");
}

TEST_F(CellStoreTest, RefusesACellOutsideTheStudyAndALineOfAnotherShape) {
  const std::string path = file("cells.jsonl");
  write(path, line(0).dump() + "\n" + line(3).dump() + "\n");
  InputError e = error_of([&] { CellStore(path, kSchema, "d1", 3).read(false); });
  EXPECT_EQ(e.path(), path + ":2");
  EXPECT_EQ(e.reason(), "cell 3 is not a cell of this study (it has 3)");
  EXPECT_EQ(CellStore(path, kSchema, "d1", 4).read(false).size(), 2u);

  // The shape: "value" an integer, "part" an object or null holding a number or null "x".
  const json shape = {{"value", "integer"}, {"part", {{"?", true}, {"x", "number?"}}}};
  json good = line(1);
  good["part"] = {{"x", nullptr}};
  json null_part = line(2);
  null_part["part"] = nullptr;
  write(path, good.dump() + "\n" + null_part.dump() + "\n");
  EXPECT_EQ(CellStore(path, kSchema, "d1", 3, shape).read(false).size(), 2u);
  json bad = good;
  bad["part"]["x"] = "7";
  bad["cell"] = 2;
  write(path, good.dump() + "\n" + bad.dump() + "\n");
  e = error_of([&] { CellStore(path, kSchema, "d1", 3, shape).read(false); });
  EXPECT_EQ(e.path(), path + ":2");
  EXPECT_EQ(e.reason().substr(0, 48), "field part.x: expected a number or null, got str");
  bad = good;
  bad.erase("value");
  write(path, bad.dump() + "\n");
  e = error_of([&] { CellStore(path, kSchema, "d1", 3, shape).read(false); });
  EXPECT_EQ(e.reason().substr(0, 24), "field value is missing; ");
  bad = good;
  bad["value"] = 1.5;
  write(path, bad.dump() + "\n");
  e = error_of([&] { CellStore(path, kSchema, "d1", 3, shape).read(false); });
  EXPECT_EQ(e.reason().substr(0, 44), "field value: expected an integer, got number");
}

TEST_F(CellStoreTest, MergeRefusesACellPastItsSpecsCellCountAndAnotherShape) {
  json inside = line(1);
  inside["spec"]["cells"] = 2;
  json past = line(2);
  past["spec"]["cells"] = 2;
  write(file("a.jsonl"), inside.dump() + "\n" + past.dump() + "\n");
  InputError e = error_of([&] { merge_cell_files({file("a.jsonl")}, kSchema); });
  EXPECT_EQ(e.path(), file("a.jsonl") + ":2");
  EXPECT_EQ(e.reason(), "cell 2 is not a cell of its study (spec.cells = 2)");
  write(file("b.jsonl"), inside.dump() + "\n");
  EXPECT_EQ(merge_cell_files({file("b.jsonl")}, kSchema).size(), 1u);
  e = error_of([&] { merge_cell_files({file("b.jsonl")}, kSchema, {{"missing", "number"}}); });
  EXPECT_EQ(e.path(), file("b.jsonl") + ":1");
  EXPECT_EQ(e.reason().substr(0, 25), "field missing is missing;");
}

TEST_F(CellStoreTest, MeasuredCellsCarryWhereAndHowTheyRan) {
  const CellStore store(file("cells.jsonl"), kSchema, "d1", 4);
  std::vector<json> finished;
  measure_cells(store, {0, 1, 2}, 2, [](int cell) { return line(cell); },
                [&](int, const json& l) { finished.push_back(l); });
  ASSERT_EQ(finished.size(), 3u);
  const std::vector<json> lines = store.read(false);
  ASSERT_EQ(lines.size(), 3u);
  for (const json& l : lines) {
    const json& p = l.at("provenance");
    EXPECT_EQ(p.at("rank"), 0);  // one process: rank 0 of 1
    EXPECT_EQ(p.at("ranks"), 1);
    EXPECT_EQ(p.at("threads"), 2);
    EXPECT_FALSE(p.at("host").get<std::string>().empty());
    EXPECT_FALSE(p.at("build").at("git_commit").get<std::string>().empty());
    // ISO 8601, UTC, to the millisecond: 2026-01-31T12:34:56.789Z
    EXPECT_EQ(p.at("finished_at").get<std::string>().size(), 24u);
    EXPECT_EQ(p.at("finished_at").get<std::string>().back(), 'Z');
    EXPECT_EQ(l.at("value"), 10 * l.at("cell").get<int>());  // the measurement as it was
  }
}

}  // namespace
}  // namespace etdmpc::bench
