// Overrides by JSON path ("agents[0].state.v=140", {"path": value} sets): what they set, what they
// refuse and how the refusal reads, and that an absurdly long path is refused, not a crash.
#include "common/json_path.hpp"

#include <string>

#include <gtest/gtest.h>

#include "common/input_error.hpp"

namespace {

using etdmpc::InputError;
using nlohmann::json;

// The shape of a scenario file, which is where overrides are used most.
json document() {
  return json::parse(R"({
    "name": "three",
    "weights": {"alpha": 1, "beta": 1, "gamma": 0.5},
    "agents": [{"id": 1, "state": {"v": 100}}, {"id": 2, "state": {"v": 100}},
               {"id": 3, "state": {"v": 100}}],
    "trigger": {"policy": "event"}
  })");
}

TEST(JsonPath, ParsesKeysAndIndices) {
  const auto steps = etdmpc::parse_json_path("agents[10][2].state.v");
  ASSERT_TRUE(steps.has_value());
  ASSERT_EQ(steps->size(), 5u);
  EXPECT_EQ((*steps)[0].key, "agents");
  EXPECT_FALSE((*steps)[0].is_index);
  EXPECT_TRUE((*steps)[1].is_index);
  EXPECT_EQ((*steps)[1].index, 10u);
  EXPECT_EQ((*steps)[2].index, 2u);
  EXPECT_EQ((*steps)[3].key, "state");
  EXPECT_EQ((*steps)[4].key, "v");
  // Keys may hold any character but '.', '[' and ']'.
  const auto odd = etdmpc::parse_json_path("a b-c/d");
  ASSERT_TRUE(odd.has_value());
  EXPECT_EQ(odd->front().key, "a b-c/d");
  EXPECT_EQ(etdmpc::parse_json_path("x[007]")->back().index, 7u);
  EXPECT_EQ(etdmpc::parse_json_path("x[999999999]")->back().index, 999999999u);
}

TEST(JsonPath, RefusesMalformedPaths) {
  for (const char* bad : {"", ".a", "a.", "a..b", "[0]", "a[]", "a[x]", "a[-1]", "a[1", "a]",
                          "a[0]b", "a[0].", "a[1234567890]", "a.[0]"}) {
    EXPECT_FALSE(etdmpc::parse_json_path(bad).has_value()) << bad;
  }
}

TEST(JsonPath, OverrideSetsNumbersStringsAndObjects) {
  json d = document();
  etdmpc::apply_override(d, "weights.gamma=0");
  EXPECT_EQ(d["weights"]["gamma"], 0);
  etdmpc::apply_override(d, "trigger.policy=always");  // not JSON: taken as a string
  EXPECT_EQ(d["trigger"]["policy"], "always");
  etdmpc::apply_override(d, "agents[0].state.v=140");
  EXPECT_EQ(d["agents"][0]["state"]["v"], 140);
  EXPECT_EQ(d["agents"][1]["state"]["v"], 100);
  etdmpc::apply_override(d, "trigger={\"policy\": \"always\"}");
  EXPECT_EQ(d["trigger"], json({{"policy", "always"}}));
  etdmpc::apply_override(d, "name=a=b");  // split at the first '='
  EXPECT_EQ(d["name"], "a=b");
  etdmpc::apply_override(d, "trigger.eps_o=40");  // a missing last key is created
  EXPECT_EQ(d["trigger"]["eps_o"], 40);
  etdmpc::apply_override(d, "name=\"42\"");  // quoted: the JSON string, not the number
  EXPECT_EQ(d["name"], "42");
}

InputError override_error(const json& base, const std::string& assignment) {
  json d = base;
  try {
    etdmpc::apply_override(d, assignment);
  } catch (const InputError& e) {
    EXPECT_EQ(d, base) << "a failed override changed the document";
    return e;
  }
  ADD_FAILURE() << "no InputError for " << assignment;
  return InputError("", "");
}

TEST(JsonPath, BadOverridesNameTheOverride) {
  const json base = document();
  auto expect = [&](const std::string& assignment, const std::string& path,
                    const std::string& what) {
    const InputError e = override_error(base, assignment);
    EXPECT_EQ(e.path(), path) << e.what();
    EXPECT_EQ(e.reason(), what);
  };
  expect("weights.gamma", "weights.gamma",
         "override \"weights.gamma\" has no '='; expected path=value, e.g. a.b=1");
  expect("agents[5].state.v=1", "agents[5].state.v",
         "override \"agents[5].state.v=1\": index 5 is out of range; agents has 3 element(s)");
  expect("zones[0].d_safe=1", "zones[0].d_safe",
         "override \"zones[0].d_safe=1\": zones does not exist");
  expect("foo[0].bar=1", "foo[0].bar", "override \"foo[0].bar=1\": foo does not exist");
  expect("name.x=1", "name.x", "override \"name.x=1\": name is a string, not an object");
  expect("weights[0]=1", "weights[0]",
         "override \"weights[0]=1\": weights is an object, not an array");
  expect("agents[0][1]=1", "agents[0][1]",
         "override \"agents[0][1]=1\": agents[0] is an object, not an array");
  expect("agents[x].id=1", "agents[x].id",
         "override \"agents[x].id=1\": malformed path; expected e.g. agents[0].state.v");
  expect("weights..gamma=1", "weights..gamma",
         "override \"weights..gamma=1\": malformed path; expected e.g. agents[0].state.v");
  expect("=1", "", "override \"=1\": malformed path; expected e.g. agents[0].state.v");
  // The top level of an array document is named as "the document".
  EXPECT_EQ(override_error(json::array({1, 2}), "a=1").reason(),
            "override \"a=1\": the document is an array, not an object");
}

TEST(JsonPath, AVeryLongPathIsRefusedNotACrash) {
  // A 30 000-character path (std::regex used to recurse once per character and overflow the
  // stack): an InputError saying how long the path is, on one short line.
  const json base = document();
  for (const std::string& path : {std::string(30000, 'a'), "weights" + std::string(29993, '.'), [] {
                                    std::string p = "agents";
                                    while (p.size() < 30000) p += "[0]";
                                    return p;
                                  }()}) {
    const InputError e = override_error(base, path + "=1");
    EXPECT_NE(e.reason().find("the path has " + std::to_string(path.size()) +
                              " characters; expected at most 1000"),
              std::string::npos)
        << e.reason().substr(0, 200);
    EXPECT_LT(std::string(e.what()).size(), 300u);
  }
  // At the limit, a well-formed path still works.
  json d = {{std::string(etdmpc::kMaxJsonPathLength, 'k'), 0}};
  etdmpc::apply_override(d, std::string(etdmpc::kMaxJsonPathLength, 'k') + "=1");
  EXPECT_EQ(d[std::string(etdmpc::kMaxJsonPathLength, 'k')], 1);
  // In a set, the long key is refused at the set's path.
  json s = base;
  try {
    etdmpc::apply_overrides(s, {{std::string(30000, 'b'), 1}}, "closed_loop.set");
    ADD_FAILURE() << "no InputError for a long key in a set";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "closed_loop.set");
    EXPECT_LT(std::string(e.what()).size(), 300u);
  }
}

TEST(JsonPath, ADeeplyNestedValueIsRefusedNotACrash) {
  // trigger=[[[...]]] 100 000 levels deep (found by fuzz/scenario_fuzzer.cpp): copying the
  // document overflowed the stack. The value is refused as a file would be, and so is a key given
  // twice; a bare word is still a string.
  const json base = document();
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const InputError e = override_error(base, "trigger=" + deep);
  EXPECT_EQ(e.path(), "trigger");
  EXPECT_NE(e.reason().find("nested deeper than 200 levels"), std::string::npos) << e.reason();
  EXPECT_LT(std::string(e.what()).size(), 300u);
  EXPECT_NE(override_error(base, R"(trigger={"policy":"event","policy":"always"})")
                .reason()
                .find("appears twice"),
            std::string::npos);
  json d = base;
  etdmpc::apply_override(d, "name=[unclosed");
  EXPECT_EQ(d["name"], "[unclosed");
}

// A block the document does not have yet (a scenario without "network") is created, objects all
// the way down; an index below a missing key is refused with the document untouched.
TEST(JsonPath, MissingObjectsOnThePathAreCreated) {
  json d = document();
  const json before = d;
  etdmpc::apply_override(d, "network.loss=0.1");
  etdmpc::apply_override(d, "network.burst.enter=0.05");
  EXPECT_EQ(d["network"], json({{"loss", 0.1}, {"burst", {{"enter", 0.05}}}}));
  json untouched = before;
  EXPECT_THROW(etdmpc::apply_override(untouched, "faults.list[0].agent=1"), InputError);
  EXPECT_EQ(untouched, before);
}

TEST(JsonPath, ApplyOverridesAppliesEveryEntryAndReportsAtTheSet) {
  json d = document();
  etdmpc::apply_overrides(d, {{"trigger.eps_o", 40}, {"agents[2].state.v", 90}, {"seed", 7}},
                          "variants[0].set");
  EXPECT_EQ(d["trigger"]["eps_o"], 40);
  EXPECT_EQ(d["agents"][2]["state"]["v"], 90);
  EXPECT_EQ(d["seed"], 7);
  try {
    etdmpc::apply_overrides(d, {{"zones[0].d_safe", 1800}}, "variants[0].set");
    ADD_FAILURE() << "no error for a missing container";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "variants[0].set");
    EXPECT_EQ(e.reason(), "override \"zones[0].d_safe\": zones does not exist");
  }
  try {
    etdmpc::apply_overrides(d, json::array(), "variants[0].set");
    ADD_FAILURE() << "no error for a non-object set";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "variants[0].set");
    EXPECT_EQ(e.reason(), "expected an object mapping override paths to values, got an array");
  }
}

}  // namespace
