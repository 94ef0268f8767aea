#include "common/time.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace ehsteer {
namespace {

TEST(TimeConversion, RoundsToTheNearestNanosecond) {
  EXPECT_EQ(FromSeconds(1.5), 1'500'000'000);
  EXPECT_EQ(FromSeconds(-0.25), -250'000'000);
  EXPECT_EQ(FromMs(2.0), 2'000'000);
  EXPECT_EQ(FromSeconds(kMaxTimeS), static_cast<TimeNs>(9.0e18));
}

TEST(TimeConversion, SecondsWithoutATimeNsAreABrokenInvariantNotAWrappedTime) {
  // Before the check, 1e12 s wrapped to a negative time and NaN to INT64_MIN.
  for (const double s : {1e12, -1e12, std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN(), 9.3e9}) {
    EXPECT_THROW(FromSeconds(s), std::logic_error) << s;
  }
}

TEST(TimeConversion, UserSecondsOutOfRangeAreAConfigErrorNamingTheField) {
  try {
    SecondsToNs("--duration", 1e12);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--duration = 1000000000000: must be a finite time within +-9e+09 s");
  }
  EXPECT_THROW(SecondsToNs("--duration", std::numeric_limits<double>::quiet_NaN()), ConfigError);
  EXPECT_EQ(SecondsToNs("--duration", 3.0), 3 * kNsPerS);
}

}  // namespace
}  // namespace ehsteer
