// Strict JSON reading: suggestions, types, finiteness, one-line errors.
#include "common/json_reader.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "tests/input_error_support.hpp"

namespace {

using etdmpc::InputError;
using etdmpc::JsonObjectReader;
using etdmpc::parse_json_text;
using nlohmann::json;

using etdmpc::test_support::error_of;

TEST(JsonReader, AKeyGivenTwiceIsRefusedNotSilentlyReplaced) {
  try {
    parse_json_text(R"({"timing": {"duration_s": -5, "duration_s": 7}})", "s.json");
    ADD_FAILURE() << "a duplicate key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "s.json");
    EXPECT_EQ(e.reason(), "the key \"duration_s\" appears twice in one object; give it once");
  }
  // The same key in different objects is fine.
  EXPECT_EQ(parse_json_text(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 3}, {"x": 4}]})", "s")
                .at("c")[1]
                .at("x"),
            4);
}

TEST(JsonReader, DeepNestingIsRefusedWhileParsing) {
  // 10^5 levels: copying such a value would overflow the stack; the parser stops at the limit.
  const std::string deep =
      "{\"policy\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  try {
    parse_json_text(deep, "t.json");
    ADD_FAILURE() << "a 10^5-deep document was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "t.json");
    EXPECT_NE(e.reason().find("nested deeper than 200 levels"), std::string::npos) << e.reason();
  }
  const std::string fine = std::string(150, '[') + std::string(150, ']');
  EXPECT_TRUE(parse_json_text(fine, "ok.json").is_array());
}

TEST(JsonReader, FinishSuggestsTheNearestKnownField) {
  const json v = {{"alpha", 1}, {"alpah", 2}};
  JsonObjectReader r(v, "weights");
  EXPECT_DOUBLE_EQ(r.number("alpha"), 1);
  const InputError e = error_of([&] { r.finish(); });
  EXPECT_EQ(e.path(), "weights.alpah");
  EXPECT_EQ(e.reason(), "unknown field; did you mean \"alpha\"?");
}

TEST(JsonReader, FinishListsKnownFieldsWhenNoneIsClose) {
  const json v = {{"alpha", 1}, {"beta", 2}, {"something_else_entirely", 3}};
  JsonObjectReader r(v, "");
  r.number("alpha");
  r.allow("beta");
  const InputError e = error_of([&] { r.finish(); });
  EXPECT_EQ(e.path(), "something_else_entirely");
  EXPECT_EQ(e.reason(), "unknown field; known fields: alpha, beta");
}

TEST(JsonReader, FinishAcceptsAllowedAndDefaultedFields) {
  const json v = {{"a", 1}, {"b", "x"}};
  JsonObjectReader r(v, "p");
  EXPECT_EQ(r.integer("a"), 1);
  r.allow("b");
  EXPECT_DOUBLE_EQ(r.number_or("c", 2.5), 2.5);
  EXPECT_EQ(r.string_or("d", "dflt"), "dflt");
  EXPECT_TRUE(r.boolean_or("e", true));
  EXPECT_EQ(r.integer_or("f", 7), 7);
  EXPECT_EQ(r.optional("g"), nullptr);
  EXPECT_NO_THROW(r.finish());
}

TEST(JsonReader, TypesAndFiniteness) {
  const json v = {{"s", "text"},
                  {"inf", std::numeric_limits<double>::infinity()},
                  {"nan", std::nan("")},
                  {"half", 2.5},
                  {"whole", 2.0},
                  {"flag", 1},
                  {"huge", std::numeric_limits<std::uint64_t>::max()}};
  JsonObjectReader r(v, "x");
  auto expect = [](const InputError& e, const std::string& path, const std::string& words) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  };
  expect(error_of([&] { r.number("missing"); }), "x.missing", "missing required field");
  expect(error_of([&] { r.number("s"); }), "x.s", "expected a number, got a string");
  expect(error_of([&] { r.number("inf"); }), "x.inf", "expected a finite number");
  expect(error_of([&] { r.number("nan"); }), "x.nan", "expected a finite number");
  expect(error_of([&] { r.integer("half"); }), "x.half", "expected a whole number, got 2.5");
  EXPECT_EQ(r.integer("whole"), 2);
  expect(error_of([&] { r.integer("s"); }), "x.s", "expected a whole number, got a string");
  expect(error_of([&] { r.integer("huge"); }), "x.huge", "too large");
  expect(error_of([&] { r.boolean("flag"); }), "x.flag", "expected true or false");
  expect(error_of([&] { r.string("half"); }), "x.half", "expected a string, got a number");
}

TEST(JsonReader, FixedSizeNumberArrays) {
  const json v = {{"p", {1, 2}}, {"q", {1, 2, 3}}, {"r", {1, "2"}}, {"s", 3}};
  JsonObjectReader r(v, "zone");
  EXPECT_EQ(r.numbers("p", 2), (std::vector<double>{1, 2}));
  const InputError size = error_of([&] { r.numbers("q", 2); });
  EXPECT_EQ(size.path(), "zone.q");
  EXPECT_EQ(size.reason(), "expected an array of 2 numbers, got 3");
  EXPECT_EQ(error_of([&] { r.numbers("r", 2); }).path(), "zone.r[1]");
  EXPECT_EQ(error_of([&] { r.numbers("s", 2); }).reason(), "expected an array, got a number");
}

TEST(JsonReader, NonObjectsAndPaths) {
  EXPECT_EQ(error_of([] { JsonObjectReader(json::array(), ""); }).path(), "(top level)");
  const InputError e = error_of([] { JsonObjectReader(json(3), "timing"); });
  EXPECT_EQ(e.path(), "timing");
  EXPECT_EQ(e.reason(), "expected an object, got a number");
  EXPECT_EQ(etdmpc::join_path("a.b", "c"), "a.b.c");
  EXPECT_EQ(etdmpc::join_path("", "c"), "c");
  EXPECT_EQ(etdmpc::index_path("agents", 2), "agents[2]");
  EXPECT_EQ(etdmpc::describe_type(json(nullptr)), "null");
  EXPECT_EQ(etdmpc::describe_type(json(true)), "a boolean");
}

TEST(JsonReader, MalformedTextIsOneLineAtTheSource) {
  for (const char* text : {"{\"a\": ", "[1, 2,]", "{\"a\": 1e999}"}) {
    const InputError e = error_of([&] { etdmpc::parse_json_text(text, "s.json"); });
    EXPECT_EQ(e.path(), "s.json");
    const std::string what = e.what();
    EXPECT_NE(what.find("malformed JSON"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.find("[json.exception"), std::string::npos) << what;
  }
  EXPECT_EQ(etdmpc::parse_json_text("{\"a\": [1, 2]}", "s.json")["a"][1], 2);
  const InputError missing =
      error_of([] { etdmpc::read_json_file("/nonexistent/etdmpc/no-such-file.json"); });
  EXPECT_EQ(missing.path(), "/nonexistent/etdmpc/no-such-file.json");
  EXPECT_NE(std::string(missing.what()).find("cannot open"), std::string::npos);
}

}  // namespace
