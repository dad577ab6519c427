#include "common/did_you_mean.hpp"

#include <gtest/gtest.h>

namespace {

TEST(DidYouMean, EditDistance) {
  EXPECT_EQ(etdmpc::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(etdmpc::edit_distance("", "abc"), 3u);
  EXPECT_EQ(etdmpc::edit_distance("abc", ""), 3u);
  EXPECT_EQ(etdmpc::edit_distance("alpha", "alpha"), 0u);
  EXPECT_EQ(etdmpc::edit_distance("alpah", "alpha"), 2u);  // a transposition is two edits
  EXPECT_EQ(etdmpc::edit_distance("eps_oo", "eps_o"), 1u);
}

TEST(DidYouMean, NearestName) {
  const std::vector<std::string> fields{"alpha", "beta", "mu", "gamma"};
  EXPECT_EQ(etdmpc::nearest_name("alpah", fields), "alpha");
  EXPECT_EQ(etdmpc::nearest_name("gama", fields), "gamma");
  EXPECT_EQ(etdmpc::nearest_name("completely_unrelated", fields), "");
  EXPECT_EQ(etdmpc::nearest_name("alpha", {}), "");
  // Case does not count: "st" is "ST" (0 edits apart), not "E1" (2 edits, as "st" is written).
  EXPECT_EQ(etdmpc::nearest_name("st", {"E1", "E2", "ST"}), "ST");
  EXPECT_EQ(etdmpc::nearest_name("e4-AHEAD", {"E4", "E4-ahead"}), "E4-ahead");
}

TEST(DidYouMean, SuggestionAndUnknownNameWording) {
  const std::vector<std::string> backends{"ipopt", "nlopt", "pso"};
  EXPECT_EQ(etdmpc::did_you_mean("psoo", backends), "; did you mean \"pso\"?");
  EXPECT_EQ(etdmpc::did_you_mean("completely_unrelated", backends), "");
  EXPECT_EQ(etdmpc::name_list(backends), "ipopt, nlopt, pso");
  EXPECT_EQ(etdmpc::name_list({}), "");
  EXPECT_EQ(etdmpc::unknown_name("backend", "psoo", backends),
            "unknown backend \"psoo\"; did you mean \"pso\"? (known: ipopt, nlopt, pso)");
  EXPECT_EQ(etdmpc::unknown_name("backend", "xyzzy-unrelated", backends),
            "unknown backend \"xyzzy-unrelated\" (known: ipopt, nlopt, pso)");
  EXPECT_EQ(etdmpc::unknown_name("variant", "fast", {}), "unknown variant \"fast\" (none known)");
}

}  // namespace
