// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/exceptions.h>

#include <gtest/gtest.h>

TEST(Printable, EscapesControlBytesAndBrokenUtf8AndKeepsTheRest)
{
  EXPECT_EQ(roomscan::printable("plain 'text', 1.5 m"), "plain 'text', 1.5 m");
  EXPECT_EQ(roomscan::printable(std::string("a\x01\x1b[2Jb\x7f", 8)), "a\\x01\\x1b[2Jb\\x7f");
  EXPECT_EQ(roomscan::printable(std::string("\0z", 2)), "\\x00z");
  EXPECT_EQ(roomscan::printable("Gr\xc3\xb6\xc3\x9f"
                                "e \xe2\x82\xac"),
            "Gr\xc3\xb6\xc3\x9f"
            "e \xe2\x82\xac");                                       // valid UTF-8 stays
  EXPECT_EQ(roomscan::printable("\xff\xfe\xc3"), "\\xff\\xfe\\xc3"); // no UTF-8: escaped
  EXPECT_EQ(roomscan::printable("\xc0\xaf"), "\\xc0\\xaf");          // overlong form: escaped
  EXPECT_EQ(roomscan::printable("line\nnext"), "line\\x0anext");
}
