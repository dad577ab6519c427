// What every study spec reads the same way: the header, relative paths and seed lists.
#include "bench/study_spec.hpp"

#include <gtest/gtest.h>

#include "common/input_error.hpp"

namespace etdmpc::bench {
namespace {

using nlohmann::json;

// The InputError that reading the header of `spec` raises (a test failure if none).
InputError header_error(const json& spec) {
  try {
    JsonObjectReader r(spec, "s.json");
    read_study_header(r, "etdmpc.x/1");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for " << spec.dump();
  return InputError("", "");
}

TEST(StudySpec, HeaderNeedsANameAndTakesTheSchemaAndDescription) {
  const json full = {{"schema", "etdmpc.x/1"}, {"name", "n"}, {"description", "d"}};
  JsonObjectReader r(full, "s.json");  // (the reader keeps a reference: no temporaries)
  const StudyHeader h = read_study_header(r, "etdmpc.x/1");
  EXPECT_EQ(h.name, "n");
  EXPECT_EQ(h.description, "d");
  EXPECT_NO_THROW(r.finish());  // every header field is known to the reader
  const json bare = {{"name", "n"}};
  JsonObjectReader b(bare, "s.json");
  EXPECT_EQ(read_study_header(b, "etdmpc.x/1").description, "");  // schema optional too

  InputError e = header_error({{"name", ""}});
  EXPECT_EQ(e.path(), "s.json.name");
  EXPECT_EQ(e.reason(), "expected a non-empty name");
  e = header_error({{"description", "d"}});
  EXPECT_EQ(e.path(), "s.json.name");
  EXPECT_EQ(e.reason(), "missing required field");
  e = header_error({{"schema", "etdmpc.y/1"}, {"name", "n"}});
  EXPECT_EQ(e.path(), "s.json.schema");
  EXPECT_EQ(e.reason(), "\"etdmpc.y/1\" is not supported; expected \"etdmpc.x/1\"");
  EXPECT_EQ(header_error({{"name", 3}}).reason(), "expected a string, got a number");
}

TEST(StudySpec, PathsResolveAgainstTheSpecsFolderUnlessAbsolute) {
  EXPECT_EQ(resolve_path("data/studies", "../fhocp"), "data/fhocp");
  EXPECT_EQ(resolve_path("data/studies", "/tmp/x.json"), "/tmp/x.json");
  EXPECT_EQ(resolve_path("", "fhocp"), "fhocp");
}

TEST(StudySpec, SeedsAreACountOrAListOfDistinctSeeds) {
  EXPECT_EQ(read_seeds(3, "seeds"), (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(read_seeds(json::array({7, 0}), "seeds"), (std::vector<std::uint64_t>{7, 0}));
  EXPECT_THROW(read_seeds(0, "seeds"), InputError);
  EXPECT_THROW(read_seeds(json::array({1, 1}), "seeds"), InputError);
  EXPECT_THROW(read_seeds(json::array({-1}), "seeds"), InputError);
  EXPECT_THROW(read_seeds(json::array(), "seeds"), InputError);
}

TEST(StudySpec, ASeedIsAWholeNumberInTheScenariosRange) {
  EXPECT_EQ(parse_seed("0", "--seed"), 0);
  EXPECT_EQ(parse_seed("42", "--seed"), 42);
  EXPECT_EQ(parse_seed("9223372036854775807", "--seed"), 9223372036854775807LL);
  for (const char* bad : {"", "-1", "+1", "1e3", "1.0", " 7", "7 ", "0x10", "9223372036854775808",
                          "18446744073709551616", "99999999999999999999"}) {
    try {
      parse_seed(bad, "--seed");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), "--seed") << bad;
      EXPECT_NE(e.reason().find("expected a seed"), std::string::npos) << e.reason();
    }
  }
}

TEST(StudySpec, SeedListsFromTheCommandLine) {
  using Seeds = std::vector<std::uint64_t>;
  EXPECT_EQ(parse_seed_list("7", "--seeds"), (Seeds{7}));
  EXPECT_EQ(parse_seed_list("1-4", "--seeds"), (Seeds{1, 2, 3, 4}));
  EXPECT_EQ(parse_seed_list("1-3,8,0", "--seeds"), (Seeds{1, 2, 3, 8, 0}));
  EXPECT_EQ(parse_seed_list("9223372036854775807", "--seeds"), (Seeds{9223372036854775807ULL}));
  for (const char* bad : {"", "-1", "1-", "a", "1,,2", "3-1", "1,2,1", "1-20000",
                          "9223372036854775808", "18446744073709551616", "1.5", " 1"}) {
    try {
      parse_seed_list(bad, "--seeds");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), "--seeds") << bad;
    }
  }
}

}  // namespace
}  // namespace etdmpc::bench
