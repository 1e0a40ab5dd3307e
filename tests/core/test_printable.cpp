// printable(): what a message may quote from a file, safe on a terminal.
#include <gtest/gtest.h>

#include <string>

#include "core/printable.hpp"

namespace {

using dragdem::printable;

TEST(Printable, EscapesControlsAndBytesThatAreNotUtf8AndKeepsTheRest) {
  EXPECT_EQ(printable("plain text, ± and ζ stay\nas do\ttabs"), "plain text, ± and ζ stay\nas do\ttabs");
  EXPECT_EQ(printable("\x1b[31mred\x1b[0m"), "\\x1b[31mred\\x1b[0m");
  EXPECT_EQ(printable("a\rb\x07\x7f"), "a\\x0db\\x07\\x7f");
  EXPECT_EQ(printable(std::string("nul\0byte", 8)), "nul\\x00byte");
  EXPECT_EQ(printable("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(printable("\xc3"), "\\xc3") << "a sequence cut short";
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf") << "an overlong '/'";
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80") << "a surrogate";
  EXPECT_EQ(printable("\xc2\x9b" "2J"), "\\xc2\\x9b2J") << "C1's CSI, which terminals obey";
}

TEST(Printable, CutsLongTextAtAWholeCharacter) {
  EXPECT_EQ(printable(std::string(100, 'x'), 10), std::string(10, 'x') + "...");
  EXPECT_EQ(printable("short", 10), "short");
  EXPECT_EQ(printable("ααααα", 3), "αα...");
}

}  // namespace
