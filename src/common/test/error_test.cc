#include "common/error.h"

#include <gtest/gtest.h>

#include <string>

namespace ehsteer {
namespace {

TEST(Printable, WritesControlCharactersAsEscapesAndKeepsTheRest) {
  EXPECT_EQ(Printable("can\x1b[31m0\n\t\r\x7f" "ok ä"), "can\\x1b[31m0\\n\\t\\r\\x7fok ä");
  EXPECT_EQ(Printable(std::string("a\0b", 3)), "a\\x00b");
}

TEST(ThrowConfigError, NeverEchoesATerminalEscapeFromTheValue) {
  try {
    ThrowConfigError("--interface", "x\x1b[2J", "no frames of this interface");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--interface = x\\x1b[2J: no frames of this interface");
  }
}

}  // namespace
}  // namespace ehsteer
