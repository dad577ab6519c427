// Control characters from input are spelt out in messages: one line, nothing for the terminal
// to act on, everything else (UTF-8 included) as it was.
#include "common/printable.hpp"

#include <string>

#include <gtest/gtest.h>

namespace etdmpc {
namespace {

TEST(Printable, SpellsOutControlCharactersAndKeepsTheRest) {
  EXPECT_EQ(printable("plain text: 1.5 m/s"), "plain text: 1.5 m/s");
  EXPECT_EQ(printable("a\nb\rc\td"), "a\\nb\\rc\\td");
  EXPECT_EQ(printable(std::string("\x1b[31mred\x7f", 9)), "\\x1b[31mred\\x7f");
  EXPECT_EQ(printable(std::string("nul\0end", 7)), "nul\\x00end");
  EXPECT_EQ(printable("\xce\xbc = 3e10"), "\xce\xbc = 3e10");  // UTF-8 mu
  EXPECT_EQ(printable(""), "");
}

}  // namespace
}  // namespace etdmpc
