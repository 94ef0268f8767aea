#include "vehicle/geodetic.h"

#include <gtest/gtest.h>

#include "common/test/tolerances.h"

#include <cmath>
#include <random>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::vehicle {
namespace {

/// A step along one axis seen on the other: the projection's rounding over 1 m
constexpr double kCrossAxisTolM = 1e-6;

// A field near Daegu, South Korea (project choice of test site).
constexpr double kLat0Deg = 35.89;
constexpr double kLon0Deg = 128.61;
constexpr double kH0M = 50.0;
constexpr double kRoundTripTolM = 1e-3;
constexpr double kMetresPerDegLat = 111'000.0;  // converts a lat/lon error to metres (upper bound)

TEST(LocalFrameTest, OriginMapsToZero) {
  const LocalFrame frame(kLat0Deg, kLon0Deg, kH0M);
  const Enu e = frame.Forward(kLat0Deg, kLon0Deg, kH0M);
  EXPECT_NEAR(e.east_m, 0.0, test::kClosedFormTol);
  EXPECT_NEAR(e.north_m, 0.0, test::kClosedFormTol);
  EXPECT_NEAR(e.up_m, 0.0, test::kClosedFormTol);
}

TEST(LocalFrameTest, RoundTripGeodeticToEnuAndBackIsWithinAMillimetre) {
  const LocalFrame frame(kLat0Deg, kLon0Deg, kH0M);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> offset_deg(-0.02, 0.02);  // about +-2 km
  std::uniform_real_distribution<double> height_m(0.0, 100.0);
  for (int i = 0; i < 200; ++i) {
    const Geodetic g{kLat0Deg + offset_deg(rng), kLon0Deg + offset_deg(rng), height_m(rng)};
    const Geodetic back = frame.Reverse(frame.Forward(g));
    EXPECT_NEAR(back.lat_deg, g.lat_deg, kRoundTripTolM / kMetresPerDegLat);
    EXPECT_NEAR(back.lon_deg, g.lon_deg,
                kRoundTripTolM / (kMetresPerDegLat * std::cos(DegToRad(kLat0Deg))));
    EXPECT_NEAR(back.height_m, g.height_m, kRoundTripTolM);
  }
}

TEST(LocalFrameTest, RoundTripEnuToGeodeticAndBackIsWithinAMillimetre) {
  const LocalFrame frame(kLat0Deg, kLon0Deg, kH0M);
  const Enu e{123.4, -567.8, 2.5};
  const Enu back = frame.Forward(frame.Reverse(e));
  EXPECT_NEAR(back.east_m, e.east_m, kRoundTripTolM);
  EXPECT_NEAR(back.north_m, e.north_m, kRoundTripTolM);
  EXPECT_NEAR(back.up_m, e.up_m, kRoundTripTolM);
}

TEST(LocalFrameTest, ALatitudeStepOf1e5DegreesIsAbout1Point11MetresNorth) {
  const LocalFrame frame(kLat0Deg, kLon0Deg, kH0M);
  const Enu e = frame.Forward(kLat0Deg + 1e-5, kLon0Deg, kH0M);
  // Meridian arc at 35.9 deg N: 110.95 km per degree.
  constexpr double kStepTolM = 0.005;
  EXPECT_NEAR(e.north_m, 1.1095, kStepTolM);
  EXPECT_NEAR(e.east_m, 0.0, kCrossAxisTolM);
}

TEST(LocalFrameTest, ALongitudeStepPointsEast) {
  const LocalFrame frame(kLat0Deg, kLon0Deg, kH0M);
  const Enu e = frame.Forward(kLat0Deg, kLon0Deg + 1e-5, kH0M);
  EXPECT_GT(e.east_m, 0.85);
  EXPECT_LT(e.east_m, 0.95);
  EXPECT_NEAR(e.north_m, 0.0, kCrossAxisTolM);
}

TEST(LocalFrameTest, RejectsAnOriginLatitudeOutOfRange) {
  EXPECT_THROW(LocalFrame(91.0, 0.0, 0.0), ConfigError);
}

}  // namespace
}  // namespace ehsteer::vehicle
