#include "core/text.h"

#include <gtest/gtest.h>

namespace svr {
namespace {

TEST(Text, JoinAndShortest) {
  EXPECT_EQ(join({"a", "b", "c"}), "a, b, c");
  EXPECT_EQ(join({"a", "b"}, " or ", "'"), "'a' or 'b'");
  EXPECT_EQ(shortest(0.5), "0.5");
  EXPECT_EQ(shortest(1e-7), "1e-07");
}

TEST(Text, PrintableLineKeepsUtf8AndEscapesTheRest) {
  EXPECT_EQ(printable_line("caf\xc3\xa9 \xe2\x82\xac\ttab"), "caf\xc3\xa9 \xe2\x82\xac\ttab");
  EXPECT_EQ(printable_line("two\nlines\x7f"), "two\\x0Alines\\x7F");
  EXPECT_EQ(printable_line("bad \xc3 byte \xff"), "bad \\xC3 byte \\xFF");
  EXPECT_EQ(printable_line(std::string("nul\0", 4)), "nul\\x00");
}

}  // namespace
}  // namespace svr
