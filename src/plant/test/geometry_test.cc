// The stroke-to-steered-angle curve (plant/geometry.h): delta = asin(x / R_arm). The curve
// itself is the project's choice (the thesis shows its tractor's curve only as a plot,
// docs/plant.md); these tests check that the code is that curve, its inverse and its slope,
// and that Validate refuses an arm the cylinder could swing past.
#include "plant/geometry.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/units.h"
#include "plant/cylinder.h"

namespace ehsteer::plant {
namespace {

/// asin/sin round trips and exact-argument values: a few ulps of a 30-degree angle.
constexpr double kAngleTolDeg = 1e-12;
constexpr double kStrokeTolM = 1e-15;
/// Central difference with a 1 um step over a curve of 0.123 m radius: truncation ~1e-10.
constexpr double kSlopeRelTol = 1e-7;
constexpr double kFiniteDiffStepM = 1e-6;
/// mm of stroke per degree from an exact closed form: rounding only.
constexpr double kMmPerDegTol = 1e-12;

double HalfStrokeM() { return 0.5 * CylinderParams{}.stroke_m; }

std::string ValidationError(const SteeringGeometryParams& g, double half_stroke_m) {
  try {
    g.Validate(half_stroke_m);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SteeringGeometryTest, IsStraightAheadAtCentreStrokeAndPositiveLeftForPositiveStroke) {
  const SteeringGeometryParams g;
  EXPECT_EQ(StrokeToAngleDeg(g, 0.0), 0.0);
  EXPECT_GT(StrokeToAngleDeg(g, 0.01), 0.0);
  EXPECT_LT(StrokeToAngleDeg(g, -0.01), 0.0);
}

TEST(SteeringGeometryTest, DefaultArmGivesThirtyDegreesAtTheCylinderEndStops) {
  // 61.5 mm / 123 mm = 1/2 and asin(1/2) = 30 deg: the documented default.
  const SteeringGeometryParams g;
  EXPECT_NEAR(StrokeToAngleDeg(g, HalfStrokeM()), 30.0, kAngleTolDeg);
  EXPECT_NEAR(StrokeToAngleDeg(g, -HalfStrokeM()), -30.0, kAngleTolDeg);
}

TEST(SteeringGeometryTest, IsAnArcSineOfStrokeOverArmForAnyArm) {
  SteeringGeometryParams g;
  g.arm_length_m = 0.2;
  for (const double x : {-0.15, -0.05, 0.01, 0.1, 0.19}) {
    EXPECT_NEAR(StrokeToAngleDeg(g, x), RadToDeg(std::asin(x / 0.2)), kAngleTolDeg) << x;
  }
}

TEST(SteeringGeometryTest, TurnsEquallyLeftAndRightForEqualStrokes) {
  const SteeringGeometryParams g;
  for (int i = 0; i <= 12; ++i) {
    const double x = HalfStrokeM() * i / 12.0;
    EXPECT_EQ(StrokeToAngleDeg(g, -x), -StrokeToAngleDeg(g, x)) << x;
  }
}

TEST(SteeringGeometryTest, AngleToStrokeInvertsStrokeToAngleOverTheWholeStroke) {
  const SteeringGeometryParams g;
  for (int i = -24; i <= 24; ++i) {
    const double x = HalfStrokeM() * i / 24.0;
    EXPECT_NEAR(AngleToStrokeM(g, StrokeToAngleDeg(g, x)), x, kStrokeTolM) << x;
  }
  for (int i = -12; i <= 12; ++i) {
    const double a = 2.5 * i;
    EXPECT_NEAR(StrokeToAngleDeg(g, AngleToStrokeM(g, a)), a, kAngleTolDeg) << a;
  }
}

TEST(SteeringGeometryTest, ClampsAStrokeBeyondTheArmToNinetyDegreesInsteadOfNan) {
  const SteeringGeometryParams g;
  EXPECT_EQ(StrokeToAngleDeg(g, 1.0), 90.0);
  EXPECT_EQ(StrokeToAngleDeg(g, -1.0), -90.0);
}

TEST(SteeringGeometryTest, AngleRateIsTheSlopeOfStrokeToAngle) {
  const SteeringGeometryParams g;
  for (const double x : {-0.06, -0.03, 0.0, 0.02, 0.045, 0.06}) {
    const double numeric = (StrokeToAngleDeg(g, x + kFiniteDiffStepM) -
                            StrokeToAngleDeg(g, x - kFiniteDiffStepM)) /
                           (2.0 * kFiniteDiffStepM);
    const double analytic = AngleRateDegPerM(g, x);
    EXPECT_NEAR(analytic, numeric, kSlopeRelTol * analytic) << x;
  }
}

TEST(SteeringGeometryTest, CentreSlopeIsAbout2Point15MillimetresOfStrokePerDegree) {
  // At x = 0 the slope is 1 / R_arm rad per metre: R_arm * pi / 180 = 2.1468 mm per degree.
  const SteeringGeometryParams g;
  EXPECT_NEAR(1000.0 / AngleRateDegPerM(g, 0.0), g.arm_length_m * 1000.0 * kPi / 180.0,
              kMmPerDegTol);
}

TEST(SteeringGeometryTest, StrokePerDegreeChangesLessThanPoint4PercentWithinFiveDegrees) {
  // docs/plant.md uses the centre slope for rate conversions on that ground (cos 5 deg = 0.996).
  constexpr double kMaxRelChange = 0.004;
  const SteeringGeometryParams g;
  const double centre = AngleRateDegPerM(g, 0.0);
  const double at_five = AngleRateDegPerM(g, AngleToStrokeM(g, 5.0));
  EXPECT_GT(at_five, centre);  // the curve steepens away from centre
  EXPECT_LT(at_five / centre - 1.0, kMaxRelChange);
}

TEST(SteeringGeometryTest, AngleRateStaysFiniteAtAndBeyondTheArm) {
  const SteeringGeometryParams g;
  for (const double x : {g.arm_length_m, -g.arm_length_m, 2.0 * g.arm_length_m}) {
    const double rate = AngleRateDegPerM(g, x);
    EXPECT_TRUE(std::isfinite(rate)) << x;
    EXPECT_GT(rate, 100.0 * AngleRateDegPerM(g, 0.0)) << x;
  }
}

TEST(SteeringGeometryTest, ValidateAcceptsTheDefaultArmWithTheThesisCylinder) {
  EXPECT_EQ(ValidationError(SteeringGeometryParams{}, HalfStrokeM()), "");
}

TEST(SteeringGeometryTest, ValidateRejectsAnArmNoLongerThanHalfTheStrokeNamingTheKey) {
  SteeringGeometryParams g;
  g.arm_length_m = HalfStrokeM();
  const std::string equal = ValidationError(g, HalfStrokeM());
  EXPECT_NE(equal.find("geometry.arm_length_m = 0.0615"), std::string::npos) << equal;
  EXPECT_NE(equal.find("half the cylinder stroke"), std::string::npos) << equal;
  g.arm_length_m = 0.05;
  EXPECT_NE(ValidationError(g, HalfStrokeM()), "");
}

TEST(SteeringGeometryTest, ValidateRejectsANonPositiveOrNonFiniteArm) {
  for (const double arm : {0.0, -0.123, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    SteeringGeometryParams g;
    g.arm_length_m = arm;
    const std::string why = ValidationError(g, HalfStrokeM());
    EXPECT_NE(why.find("geometry.arm_length_m"), std::string::npos) << arm << ": " << why;
  }
}

}  // namespace
}  // namespace ehsteer::plant
