// Table1D: the piecewise-linear lookup behind the datasheet-style curves (spool metering area,
// speed-to-load). What it promises (common/table.h): linear interpolation between breakpoints,
// the end values held outside the range, no allocation on lookup, and a Validate that names the
// field for every table it refuses.
#include "common/table.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/test/counting_allocator.h"

namespace ehsteer {
namespace {

/// Interpolation of exactly representable breakpoints: only rounding in the last bits.
constexpr double kExactTol = 1e-12;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A rise then a fall: 0 -> 10 over [0, 1], 10 -> -10 over [1, 3].
Table1D RiseAndFall() { return Table1D({0.0, 1.0, 3.0}, {0.0, 10.0, -10.0}); }

/// The ConfigError message Validate throws, or "" when it accepts the table.
std::string ValidationError(const Table1D& table, const char* field) {
  try {
    table.Validate(field);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Table1DTest, InterpolatesLinearlyInsideEachSegment) {
  const Table1D t = RiseAndFall();
  ASSERT_EQ(ValidationError(t, "t"), "");
  EXPECT_NEAR(t(0.25), 2.5, kExactTol);
  EXPECT_NEAR(t(0.5), 5.0, kExactTol);
  EXPECT_NEAR(t(1.5), 5.0, kExactTol);
  EXPECT_NEAR(t(2.0), 0.0, kExactTol);
  EXPECT_NEAR(t(2.75), -7.5, kExactTol);
}

TEST(Table1DTest, ReturnsTheTabulatedValueAtEveryBreakpoint) {
  const Table1D t = RiseAndFall();
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(t(t.x(i)), t.y(i), kExactTol) << "breakpoint " << i;
  }
}

TEST(Table1DTest, HoldsTheEndValuesOutsideTheTabulatedRange) {
  const Table1D t = RiseAndFall();
  EXPECT_EQ(t(-1.0), 0.0);
  EXPECT_EQ(t(-1e300), 0.0);
  EXPECT_EQ(t(3.5), -10.0);
  EXPECT_EQ(t(kInf), -10.0);
  EXPECT_EQ(t(-kInf), 0.0);
}

TEST(Table1DTest, UsesTheLastSegmentOfAFullTable) {
  std::vector<double> xs(Table1D::kMaxPoints), ys(Table1D::kMaxPoints);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    xs[i] = static_cast<double>(i);
    ys[i] = static_cast<double>(i * i);
  }
  Table1D t;
  t.Set(xs.size(), xs.data(), ys.data());
  ASSERT_EQ(ValidationError(t, "t"), "");
  const double last = static_cast<double>(Table1D::kMaxPoints - 1);
  // Midway between the last two points: the mean of their squares.
  const double expected = 0.5 * ((last - 1.0) * (last - 1.0) + last * last);
  EXPECT_NEAR(t(last - 0.5), expected, kExactTol * expected);
}

TEST(Table1DTest, PassesANanQueryThroughInsteadOfReturningAnEndValue) {
  // An end value would hide the caller's bad input; NaN lets its own check catch it.
  EXPECT_TRUE(std::isnan(RiseAndFall()(kNan)));
}

TEST(Table1DTest, LookupAllocatesNothing) {
  const Table1D t = RiseAndFall();
  double sum = 0.0;
  const long before = testing::AllocationCount();
  for (int i = 0; i < 1000; ++i) sum += t(0.004 * i - 0.5);
  EXPECT_EQ(testing::AllocationCount(), before);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(Table1DTest, ValidateRejectsXThatDoesNotStrictlyIncreaseAndNamesTheFieldAndPoint) {
  const std::string falling = ValidationError(Table1D({0.0, 2.0, 1.0}, {0.0, 1.0, 2.0}), "ehpv.area");
  EXPECT_NE(falling.find("ehpv.area"), std::string::npos) << falling;
  EXPECT_NE(falling.find("x[2] = 1"), std::string::npos) << falling;
  EXPECT_NE(falling.find("strictly increasing"), std::string::npos) << falling;

  const std::string repeated = ValidationError(Table1D({0.0, 1.0, 1.0}, {0.0, 1.0, 2.0}), "t");
  EXPECT_NE(repeated.find("x[2] = 1"), std::string::npos) << repeated;
}

TEST(Table1DTest, ValidateRejectsXAndYOfDifferentLengths) {
  const std::string why = ValidationError(Table1D({0.0, 1.0, 2.0}, {0.0, 1.0}), "load.table");
  EXPECT_NE(why.find("load.table"), std::string::npos) << why;
  EXPECT_NE(why.find("same length"), std::string::npos) << why;
}

TEST(Table1DTest, ValidateRejectsMorePointsThanTheTableHolds) {
  std::vector<double> xs(Table1D::kMaxPoints + 1), ys(Table1D::kMaxPoints + 1, 0.0);
  for (std::size_t i = 0; i < xs.size(); ++i) xs[i] = static_cast<double>(i);
  Table1D t;
  t.Set(xs.size(), xs.data(), ys.data());
  const std::string why = ValidationError(t, "t");
  EXPECT_NE(why.find("at most 24"), std::string::npos) << why;
}

TEST(Table1DTest, ValidateRejectsFewerThanTwoPoints) {
  const std::string empty = ValidationError(Table1D{}, "t");
  EXPECT_NE(empty.find("needs at least 2 points"), std::string::npos) << empty;
  const std::string single = ValidationError(Table1D({1.0}, {2.0}), "t");
  EXPECT_NE(single.find("needs at least 2 points"), std::string::npos) << single;
}

TEST(Table1DTest, ValidateRejectsANonFiniteBreakpointOrValue) {
  const std::string nan_y = ValidationError(Table1D({0.0, 1.0}, {0.0, kNan}), "curve");
  EXPECT_NE(nan_y.find("curve = nan"), std::string::npos) << nan_y;
  const std::string inf_x = ValidationError(Table1D({0.0, kInf}, {0.0, 1.0}), "curve");
  EXPECT_NE(inf_x.find("curve = inf"), std::string::npos) << inf_x;
}

TEST(Table1DTest, SetReplacesTheContentsAndClearsAnEarlierSizeError) {
  Table1D t({0.0, 1.0, 2.0}, {0.0, 1.0});  // mismatched: refused
  ASSERT_NE(ValidationError(t, "t"), "");
  const double xs[] = {10.0, 20.0};
  const double ys[] = {1.0, 3.0};
  t.Set(2, xs, ys);
  EXPECT_EQ(ValidationError(t, "t"), "");
  EXPECT_EQ(t.size(), 2u);
  EXPECT_NEAR(t(15.0), 2.0, kExactTol);
}

}  // namespace
}  // namespace ehsteer
