// Byte-exact codec tests. Every expected frame is written out from docs/can-database.md by hand:
// little-endian fields, reserved bits 1, unused bytes 0xFF.
#include "can/messages.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "can/test/test_frames.h"
#include "common/test/tolerances.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::can {
namespace {

using test::Describe;
using test::MakeFrame;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint8_t kGnssSa = 0x1D;
constexpr std::uint8_t kEcuSa = 0x19;
constexpr std::uint8_t kTrackerSa = 0x1C;
// A decoded value against the one encoded: a whole number of its resolution comes back but for
// the multiplication's rounding (of order 1e-15 relative; 1e-9 leaves room for values up to 1e5).
constexpr double kScaledRoundTripTol = 1e-9;
// Half a resolution step plus that rounding: a value between two steps comes back as the nearer.
constexpr double kHalfStepRoundingTol = 1e-9;
// Attitude's yaw is sent in 1e-4 rad steps (docs/can-database.md): -2.0 rad is not a whole number of them.
constexpr double kAttitudeYawResolutionRad = 1e-4;

#define EXPECT_FRAME_EQ(actual, expected) EXPECT_EQ(Describe(actual), Describe(expected))

// --- 1. GNSS Position Rapid Update -------------------------------------------------------------
TEST(GnssPosition, EncodesLatLonAsLittleEndianInt32) {
  const Frame f = Encode(GnssPositionRapidUpdate{45.0, -93.5}, kGnssSa);
  // 45.0 deg = 450000000 = 0x1AD27480; -93.5 deg = -935000000 = 0xC8450840.
  EXPECT_FRAME_EQ(f, MakeFrame(0x09F8011D, true, {0x80, 0x74, 0xD2, 0x1A, 0x40, 0x08, 0x45, 0xC8}));
}

TEST(GnssPosition, MissingAndNanAreNotAvailable) {
  const Frame f = Encode(GnssPositionRapidUpdate{std::nullopt, kNan}, kGnssSa);
  EXPECT_FRAME_EQ(f, MakeFrame(0x09F8011D, true, {0xFF, 0xFF, 0xFF, 0x7F, 0xFF, 0xFF, 0xFF, 0x7F}));
  const auto d = DecodeGnssPositionRapidUpdate(f);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_FALSE(d.value.latitude_deg.has_value());
  EXPECT_FALSE(d.value.longitude_deg.has_value());
}

TEST(GnssPosition, ClampsLatitudeToPole) {
  const Frame f = Encode(GnssPositionRapidUpdate{95.0, -kInf}, kGnssSa);
  // 90 deg = 0x35A4E900, -180 deg = -1800000000 = 0x94B62E00.
  EXPECT_FRAME_EQ(f, MakeFrame(0x09F8011D, true, {0x00, 0xE9, 0xA4, 0x35, 0x00, 0x2E, 0xB6, 0x94}));
}

TEST(GnssPosition, RoundTripsWithinResolution) {
  std::mt19937 rng(129025);
  std::uniform_real_distribution<double> lat(-90.0, 90.0);
  std::uniform_real_distribution<double> lon(-180.0, 180.0);
  for (int i = 0; i < 100; ++i) {
    const GnssPositionRapidUpdate m{lat(rng), lon(rng)};
    const auto d = DecodeGnssPositionRapidUpdate(Encode(m, kGnssSa));
    ASSERT_TRUE(d.ok);
    EXPECT_NEAR(*d.value.latitude_deg, *m.latitude_deg, kLatLonResolutionDeg / 2 + ehsteer::test::kRoundOffTol);
    EXPECT_NEAR(*d.value.longitude_deg, *m.longitude_deg, kLatLonResolutionDeg / 2 + ehsteer::test::kRoundOffTol);
  }
}

// --- 2. Speed ----------------------------------------------------------------------------------
TEST(Speed, EncodesGroundSpeedWithWaterSpeedNotAvailable) {
  Speed m;
  m.sid = 7;
  m.ground_speed_m_s = 3.45;  // 345 = 0x0159
  EXPECT_FRAME_EQ(Encode(m, kGnssSa),
                  MakeFrame(0x09F5031D, true, {0x07, 0xFF, 0xFF, 0x59, 0x01, 0xFF, 0xFF, 0xFF}));
}

TEST(Speed, ReservedBitsOfDirectionByteAreOnes) {
  Speed m;
  m.speed_direction = 0x02;
  m.water_reference_type = 0x00;
  const Frame f = Encode(m, kGnssSa);
  EXPECT_EQ(f.data[5], 0x00);
  EXPECT_EQ(f.data[6], 0xF2);
  EXPECT_EQ(f.data[7], 0xFF);
}

TEST(Speed, ClampsNegativeToZeroAndHugeBelowSpecialCodes) {
  Speed m;
  m.water_speed_m_s = -1.0;
  m.ground_speed_m_s = 1000.0;
  const Frame f = Encode(m, kGnssSa);
  EXPECT_EQ(f.data[1], 0x00);
  EXPECT_EQ(f.data[2], 0x00);
  EXPECT_EQ(f.data[3], 0xFC);
  EXPECT_EQ(f.data[4], 0xFF);
}

TEST(Speed, RoundsToNearestHundredth) {
  Speed m;
  m.ground_speed_m_s = 0.0149;
  EXPECT_EQ(Encode(m, kGnssSa).data[3], 1);
  m.ground_speed_m_s = 0.0151;
  EXPECT_EQ(Encode(m, kGnssSa).data[3], 2);
}

TEST(Speed, RoundTrips) {
  Speed m;
  m.sid = 200;
  m.ground_speed_m_s = 12.34;
  m.speed_direction = 1;
  const auto d = DecodeSpeed(Encode(m, kGnssSa));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.value.sid, 200);
  EXPECT_FALSE(d.value.water_speed_m_s.has_value());
  EXPECT_NEAR(*d.value.ground_speed_m_s, 12.34, kScaledRoundTripTol);
  EXPECT_EQ(d.value.speed_direction, 1);
  EXPECT_EQ(d.value.water_reference_type, 0xFF);
}

// --- 3. Vessel Heading -------------------------------------------------------------------------
TEST(VesselHeading, EastIsCompassNinetyDegreesAndVariationSignFlips) {
  VesselHeading m;
  m.sid = 3;
  m.yaw_rad = 0.0;        // facing east = heading pi/2 = 15708 = 0x3D5C
  m.variation_rad = 0.1;  // 0.1 rad west = -0.1 on the wire = -1000 = 0xFC18
  m.reference = HeadingReference::kTrue;
  EXPECT_FRAME_EQ(Encode(m, kGnssSa),
                  MakeFrame(0x09F1121D, true, {0x03, 0x5C, 0x3D, 0xFF, 0x7F, 0x18, 0xFC, 0xFC}));
}

TEST(VesselHeading, CompassPointsMapToEnuYaw) {
  struct Case {
    double yaw_rad;
    std::uint16_t raw;
  };
  // North, south, west; 31416 = 0x7AB8 (pi), 47124 = 0xB814 (3 pi / 2).
  for (const Case c : {Case{kPi / 2, 0}, Case{-kPi / 2, 31416}, Case{kPi, 47124}}) {
    VesselHeading m;
    m.yaw_rad = c.yaw_rad;
    const Frame f = Encode(m, kGnssSa);
    EXPECT_EQ(f.data[1] | f.data[2] << 8, c.raw) << c.yaw_rad;
  }
}

TEST(VesselHeading, JustBelowFullTurnEncodesAsNorth) {
  VesselHeading m;
  m.yaw_rad = kPi / 2 + 1e-6;  // heading 2 pi - 1e-6 rounds to 62832, the same as 0
  const Frame f = Encode(m, kGnssSa);
  EXPECT_EQ(f.data[1], 0x00);
  EXPECT_EQ(f.data[2], 0x00);
}

TEST(VesselHeading, RoundTripsYawInMinusPiToPi) {
  std::mt19937 rng(127250);
  std::uniform_real_distribution<double> yaw(-kPi + 1e-3, kPi);
  for (int i = 0; i < 100; ++i) {
    VesselHeading m;
    m.yaw_rad = yaw(rng);
    m.deviation_rad = -0.01;
    m.reference = HeadingReference::kMagnetic;
    const auto d = DecodeVesselHeading(Encode(m, kGnssSa));
    ASSERT_TRUE(d.ok) << d.reason;
    EXPECT_NEAR(*d.value.yaw_rad, *m.yaw_rad, kAngleResolutionRad / 2 + kHalfStepRoundingTol);
    EXPECT_NEAR(*d.value.deviation_rad, -0.01, kScaledRoundTripTol);
    EXPECT_FALSE(d.value.variation_rad.has_value());
    EXPECT_EQ(d.value.reference, HeadingReference::kMagnetic);
  }
}

TEST(VesselHeading, ConversionHelpersAreInverse) {
  EXPECT_NEAR(YawFromHeading(0.0), kPi / 2, ehsteer::test::kRoundOffTol);
  EXPECT_NEAR(YawFromHeading(kPi / 2), 0.0, ehsteer::test::kRoundOffTol);
  EXPECT_NEAR(YawFromHeading(3 * kPi / 2), kPi, ehsteer::test::kRoundOffTol);  // west is +pi, not -pi
  EXPECT_NEAR(HeadingFromYaw(-kPi / 2), kPi, ehsteer::test::kRoundOffTol);
  EXPECT_NEAR(HeadingFromYaw(YawFromHeading(5.0)), 5.0, ehsteer::test::kRoundOffTol);
}

// --- 4. Attitude -------------------------------------------------------------------------------
TEST(Attitude, ConvertsToNedSignsOnTheWire) {
  Attitude m;
  m.sid = 9;
  m.yaw_rad = kPi / 2 - 0.5;  // compass 0.5 rad = 5000 = 0x1388
  m.pitch_rad = 0.02;         // nose down = bow up -0.02 = -200 = 0xFF38
  m.roll_rad = 0.03;          // right side down, same sign = 300 = 0x012C
  EXPECT_FRAME_EQ(Encode(m, kGnssSa),
                  MakeFrame(0x0DF1191D, true, {0x09, 0x88, 0x13, 0x38, 0xFF, 0x2C, 0x01, 0xFF}));
}

TEST(Attitude, YawBeyondPiIsSentAsSignedAngle) {
  Attitude m;
  m.yaw_rad = kPi / 2 - 4.0;  // compass 4.0 rad = -2.2832 rad = -22832 = 0xA6D0
  const Frame f = Encode(m, kGnssSa);
  EXPECT_EQ(f.data[1], 0xD0);
  EXPECT_EQ(f.data[2], 0xA6);
  EXPECT_EQ(f.data[3], 0xFF);  // pitch not available = 0x7FFF
  EXPECT_EQ(f.data[4], 0x7F);
}

TEST(Attitude, RoundTrips) {
  Attitude m;
  m.yaw_rad = -2.0;
  m.pitch_rad = -0.1;
  m.roll_rad = 0.25;
  const auto d = DecodeAttitude(Encode(m, kGnssSa));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_NEAR(*d.value.yaw_rad, -2.0, kAttitudeYawResolutionRad);
  EXPECT_NEAR(*d.value.pitch_rad, -0.1, kScaledRoundTripTol);
  EXPECT_NEAR(*d.value.roll_rad, 0.25, kScaledRoundTripTol);
}

TEST(Attitude, ClampsRollBelowNotAvailableCode) {
  Attitude m;
  m.roll_rad = 10.0;
  const Frame f = Encode(m, kGnssSa);
  EXPECT_EQ(f.data[5], 0xFC);  // 0x7FFC, never 0x7FFF (NA)
  EXPECT_EQ(f.data[6], 0x7F);
}

// --- 5. Target Angle ---------------------------------------------------------------------------
TEST(TargetAngle, EncodesModeAndSignedCentidegrees) {
  EXPECT_FRAME_EQ(Encode(TargetAngle{true, 12.34}), MakeFrame(0x600, false, {0x01, 0xD2, 0x04}));
  EXPECT_FRAME_EQ(Encode(TargetAngle{false, -5.5}), MakeFrame(0x600, false, {0x00, 0xDA, 0xFD}));
}

TEST(TargetAngle, ClampsToInt16Extremes) {
  EXPECT_FRAME_EQ(Encode(TargetAngle{true, 400.0}), MakeFrame(0x600, false, {0x01, 0xFF, 0x7F}));
  EXPECT_FRAME_EQ(Encode(TargetAngle{true, -400.0}), MakeFrame(0x600, false, {0x01, 0x00, 0x80}));
}

TEST(TargetAngle, NanDisengagesAutoSteer) {
  EXPECT_FRAME_EQ(Encode(TargetAngle{true, kNan}), MakeFrame(0x600, false, {0x00, 0x00, 0x00}));
}

TEST(TargetAngle, RoundTripsAndRejectsUnknownMode) {
  const auto d = DecodeTargetAngle(MakeFrame(0x600, false, {0x01, 0xDA, 0xFD}));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_TRUE(d.value.auto_steer_on);
  EXPECT_NEAR(d.value.target_angle_deg, -5.5, ehsteer::test::kRoundOffTol);
  const auto bad = DecodeTargetAngle(MakeFrame(0x600, false, {0x02, 0x00, 0x00}));
  EXPECT_FALSE(bad.ok);
  EXPECT_STRNE(bad.reason, "");
}

// --- 6. Primary Steered Wheel Angle ------------------------------------------------------------
TEST(SteeredWheelAngle, StraightIs0x8000) {
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{0.0}), MakeFrame(0x105, false, {0x00, 0x80}));
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{10.25}), MakeFrame(0x105, false, {0x01, 0x84}));
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{-20.0}), MakeFrame(0x105, false, {0x30, 0x78}));
}

TEST(SteeredWheelAngle, BeyondRangeClampsToExtremeRawNeverWraps) {
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{400.0}), MakeFrame(0x105, false, {0xFE, 0xFF}));
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{-400.0}), MakeFrame(0x105, false, {0x00, 0x00}));
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{kInf}), MakeFrame(0x105, false, {0xFE, 0xFF}));
}

TEST(SteeredWheelAngle, NotAvailableIsAllOnes) {
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{std::nullopt}), MakeFrame(0x105, false, {0xFF, 0xFF}));
  EXPECT_FRAME_EQ(Encode(SteeredWheelAngle{kNan}), MakeFrame(0x105, false, {0xFF, 0xFF}));
  const auto d = DecodeSteeredWheelAngle(MakeFrame(0x105, false, {0xFF, 0xFF}));
  ASSERT_TRUE(d.ok);
  EXPECT_FALSE(d.value.wheel_angle_deg.has_value());
}

TEST(SteeredWheelAngle, RoundsToNearestCentidegree) {
  // 0.0149 deg -> 32769.49 -> 32769; 0.0151 deg -> 32769.51 -> 32770.
  EXPECT_EQ(Encode(SteeredWheelAngle{0.0149}).data[0], 0x01);
  EXPECT_EQ(Encode(SteeredWheelAngle{0.0151}).data[0], 0x02);
  EXPECT_EQ(Encode(SteeredWheelAngle{-0.0149}).data[0], 0xFF);  // 32767 = 0x7FFF
  EXPECT_EQ(Encode(SteeredWheelAngle{-0.0149}).data[1], 0x7F);
}

TEST(SteeredWheelAngle, RoundTripsAcrossRange) {
  std::mt19937 rng(0x105);
  std::uniform_real_distribution<double> deg(-327.68, 327.66);
  for (int i = 0; i < 200; ++i) {
    const double a = deg(rng);
    const auto d = DecodeSteeredWheelAngle(Encode(SteeredWheelAngle{a}));
    ASSERT_TRUE(d.ok);
    EXPECT_NEAR(*d.value.wheel_angle_deg, a, kWheelAngleResolutionDeg / 2 + kHalfStepRoundingTol);
  }
}

// --- 7. Guidance System Command ----------------------------------------------------------------
TEST(GuidanceSystemCommand, LeftCurvatureIsNegativeOnTheWire) {
  // +10 /km left = -10 on the wire: (-10 + 8032) / 0.25 = 32088 = 0x7D58; status 01 | 0xFC.
  const GuidanceSystemCommand m{10.0, CurvatureCommandStatus::kIntendedForSteering};
  EXPECT_FRAME_EQ(Encode(m, kTrackerSa, kEcuSa),
                  MakeFrame(0x0CAD191C, true, {0x58, 0x7D, 0xFD, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(GuidanceSystemCommand, StraightIsRaw32128AndReservedBitsAreOnes) {
  const Frame f =
      Encode(GuidanceSystemCommand{0.0, CurvatureCommandStatus::kNotIntendedForSteering},
             kTrackerSa, kEcuSa);
  EXPECT_FRAME_EQ(f, MakeFrame(0x0CAD191C, true, {0x80, 0x7D, 0xFC, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(GuidanceSystemCommand, RoundsToNearestQuarterHalfAwayFromZero) {
  const auto raw = [](double c) {
    const Frame f = Encode(GuidanceSystemCommand{c, {}}, kTrackerSa, kEcuSa);
    return f.data[0] | f.data[1] << 8;
  };
  EXPECT_EQ(raw(-0.1), 32128);    // wire +0.1 -> 32128.4
  EXPECT_EQ(raw(-0.2), 32129);    // wire +0.2 -> 32128.8
  EXPECT_EQ(raw(-0.125), 32129);  // exact half 32128.5
  EXPECT_EQ(raw(0.125), 32128);   // exact half 32127.5
}

TEST(GuidanceSystemCommand, ClampsNeverWraps) {
  const auto raw = [](double c) {
    const Frame f = Encode(GuidanceSystemCommand{c, {}}, kTrackerSa, kEcuSa);
    return f.data[0] | f.data[1] << 8;
  };
  EXPECT_EQ(raw(-9000.0), 0xFAFF);  // hard right beyond +8031.75 on the wire
  EXPECT_EQ(raw(9000.0), 0x0000);   // hard left beyond -8032 on the wire
  EXPECT_EQ(raw(-kInf), 0xFAFF);
  EXPECT_EQ(raw(kNan), 0xFFFF);
}

TEST(GuidanceSystemCommand, DecodesThesisThreeByteVtFrame) {
  const auto d = DecodeGuidanceSystemCommand(MakeFrame(0x0CAD1938, true, {0x80, 0x7D, 0xFD}));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_DOUBLE_EQ(*d.value.curvature_per_km, 0.0);
  EXPECT_EQ(d.value.status, CurvatureCommandStatus::kIntendedForSteering);
  EXPECT_FALSE(DecodeGuidanceSystemCommand(MakeFrame(0x0CAD1938, true, {0x80, 0x7D})).ok);
}

TEST(GuidanceSystemCommand, RawAbove0xFAFFIsNotAvailable) {
  const auto d = DecodeGuidanceSystemCommand(MakeFrame(0x0CAD191C, true, {0x00, 0xFB, 0xFF}));
  ASSERT_TRUE(d.ok);
  EXPECT_FALSE(d.value.curvature_per_km.has_value());
  EXPECT_EQ(d.value.status, CurvatureCommandStatus::kNotAvailable);
}

TEST(GuidanceSystemCommand, RoundTripsAcrossRange) {
  std::mt19937 rng(44288);
  std::uniform_real_distribution<double> c(-8031.75, 8032.0);
  for (int i = 0; i < 200; ++i) {
    const GuidanceSystemCommand m{c(rng), CurvatureCommandStatus::kIntendedForSteering};
    const auto d = DecodeGuidanceSystemCommand(Encode(m, kTrackerSa, kEcuSa));
    ASSERT_TRUE(d.ok);
    EXPECT_NEAR(*d.value.curvature_per_km, *m.curvature_per_km,
                kCurvatureResolutionPerKm / 2 + kHalfStepRoundingTol);
  }
}

// --- 8. Guidance Machine Status ----------------------------------------------------------------
TEST(GuidanceMachineStatus, PacksEveryField) {
  GuidanceMachineStatus m;
  m.estimated_curvature_per_km = 20.0;  // wire -20: 32048 = 0x7D30
  m.mechanical_system_lockout = TwoBitStatus::kNo;
  m.steering_system_readiness = TwoBitStatus::kYes;
  m.steering_input_position_status = TwoBitStatus::kError;
  m.request_reset_command_status = TwoBitStatus::kNotAvailable;  // byte 3 = 11 10 01 00
  m.guidance_limit_status = GuidanceLimitStatus::kNotLimited;    // byte 4 = 000 11111
  m.exit_reason = GuidanceExitReason::kRemoteCommandTimeout;
  m.remote_engage_switch_status = TwoBitStatus::kYes;  // byte 5 = 01 000101
  EXPECT_FRAME_EQ(Encode(m, kEcuSa),
                  MakeFrame(0x0CACFF19, true, {0x30, 0x7D, 0xE4, 0x1F, 0x45, 0xFF, 0xFF, 0xFF}));
}

TEST(GuidanceMachineStatus, DefaultsAreNotAvailable) {
  EXPECT_FRAME_EQ(Encode(GuidanceMachineStatus{}, kEcuSa),
                  MakeFrame(0x0CACFF19, true, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(GuidanceMachineStatus, OversizedExitReasonBecomesNotAvailable) {
  GuidanceMachineStatus m;
  m.exit_reason = static_cast<GuidanceExitReason>(200);
  m.remote_engage_switch_status = TwoBitStatus::kNo;
  EXPECT_EQ(Encode(m, kEcuSa).data[4], 0x3F);
}

TEST(GuidanceMachineStatus, RoundTrips) {
  GuidanceMachineStatus m;
  m.estimated_curvature_per_km = -33.25;
  m.steering_system_readiness = TwoBitStatus::kYes;
  m.guidance_limit_status = GuidanceLimitStatus::kLimitedLow;
  m.exit_reason = GuidanceExitReason::kAllClear;
  const Frame f = Encode(m, kEcuSa, kTrackerSa);
  EXPECT_EQ(f.id, 0x0CAC1C19u);
  EXPECT_EQ(f.data[3], 0x7F);
  const auto d = DecodeGuidanceMachineStatus(f);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.value, m);
}

// --- 9. Auxiliary Valve Command and Estimated Flow ---------------------------------------------
TEST(AuxValveCommand, ExtendAtHalfFlow) {
  const AuxValveCommand m = AuxValveCommandFromSetPoint(125);
  // 125 * 0.4 % = 50 %; byte 2 = resolution 00 | reserved 1s; byte 3 = extend 1 | 0x30 | fs 00.
  EXPECT_FRAME_EQ(Encode(m, kEcuSa),
                  MakeFrame(0x0CFE3019, true, {0x7D, 0xFC, 0x31, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(AuxValveCommand, ValveNumberSelectsPgnAndFailSafeFloatAndExtendedFlow) {
  AuxValveCommand m = AuxValveCommandFromSetPoint(-250, 2, FailSafeMode::kFloat);
  m.extended_port_flow_pct = 50.0;  // 32000 = 0x7D00
  EXPECT_FRAME_EQ(Encode(m, kEcuSa),
                  MakeFrame(0x0CFE3219, true, {0xFA, 0xFC, 0x72, 0x00, 0x7D, 0xFF, 0xFF, 0xFF}));
  const auto d = DecodeAuxValveCommand(Encode(m, kEcuSa));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.value.valve_number, 2);
  EXPECT_EQ(d.value.state, ValveState::kRetract);
  EXPECT_EQ(d.value.fail_safe_mode, FailSafeMode::kFloat);
  EXPECT_DOUBLE_EQ(*d.value.extended_port_flow_pct, 50.0);
  EXPECT_EQ(SetPointOf(d.value), -250);
}

TEST(AuxValveCommand, FlowClampsToZeroAndHundredPercent) {
  AuxValveCommand m;
  m.port_flow_pct = 150.0;
  EXPECT_EQ(Encode(m, kEcuSa).data[0], 250);
  m.port_flow_pct = -5.0;
  EXPECT_EQ(Encode(m, kEcuSa).data[0], 0);
  m.port_flow_pct = kNan;
  EXPECT_EQ(Encode(m, kEcuSa).data[0], 0);
}

TEST(AuxValveCommand, SetPointHelperIsSignedAndClamped) {
  EXPECT_EQ(AuxValveCommandFromSetPoint(0).state, ValveState::kBlock);
  EXPECT_DOUBLE_EQ(AuxValveCommandFromSetPoint(0).port_flow_pct, 0.0);
  EXPECT_EQ(AuxValveCommandFromSetPoint(1000).state, ValveState::kExtend);
  EXPECT_EQ(SetPointOf(AuxValveCommandFromSetPoint(1000)), 250);
  EXPECT_EQ(SetPointOf(AuxValveCommandFromSetPoint(-1000)), -250);
  for (int sp = -250; sp <= 250; ++sp) {
    const auto d = DecodeAuxValveCommand(Encode(AuxValveCommandFromSetPoint(sp), kEcuSa));
    ASSERT_TRUE(d.ok);
    EXPECT_EQ(SetPointOf(d.value), sp);
  }
  AuxValveCommand floating = AuxValveCommandFromSetPoint(100);
  floating.state = ValveState::kFloat;
  EXPECT_EQ(SetPointOf(floating), 0);
}

TEST(AuxValveCommand, DecodesDatabaseExampleFrame) {
  // docs/can-database.md: "(1700000000.000000) can0 0CFE3080#7DFF31FFFFFFFFFF".
  const auto d = DecodeAuxValveCommand(
      MakeFrame(0x0CFE3080, true, {0x7D, 0xFF, 0x31, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.value.valve_number, 0);
  EXPECT_DOUBLE_EQ(d.value.port_flow_pct, 50.0);
  EXPECT_EQ(d.value.state, ValveState::kExtend);
  EXPECT_EQ(d.value.resolution_mode, 3);
  EXPECT_FALSE(d.value.extended_port_flow_pct.has_value());
  EXPECT_EQ(SetPointOf(d.value), 125);
}

TEST(AuxValveCommand, RejectsFlowAboveHundredPercentAndForeignPgn) {
  EXPECT_FALSE(
      DecodeAuxValveCommand(MakeFrame(0x0CFE3019, true, {251, 0xFC, 0x31, 0xFF, 0xFF})).ok);
  // 0xFE40 is one past valve 15.
  EXPECT_FALSE(DecodeAuxValveCommand(MakeFrame(0x0CFE4019, true, {0, 0xFC, 0x31, 0xFF, 0xFF})).ok);
  EXPECT_TRUE(DecodeAuxValveCommand(MakeFrame(0x0CFE3F19, true, {0, 0xFC, 0x31, 0xFF, 0xFF})).ok);
}

// Fuzz finding (fuzz/frame_round_trip): 0xFAFF decoded as 100.4 % but encoded back as 0xFA00.
TEST(AuxValveCommand, RejectsExtendedFlowAboveHundredPercentAsItDoesTheStandardFlow) {
  const auto above = DecodeAuxValveCommand(MakeFrame(0x0CFE3019, true, {0, 0xFC, 0x31, 0xFF, 0xFA}));
  EXPECT_FALSE(above.ok);
  EXPECT_STREQ(above.reason, "extended port flow above 64000 (100 %)");
  const Frame full = MakeFrame(0x0CFE3019, true, {0, 0xFC, 0x31, 0x00, 0xFA});  // 64000
  const auto d = DecodeAuxValveCommand(full);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_DOUBLE_EQ(*d.value.extended_port_flow_pct, 100.0);
  EXPECT_EQ(DecodeAuxValveCommand(Encode(d.value, kEcuSa)).value, d.value);
  // 0xFB00 and above are the J1939 special codes: not used, not an error.
  const auto special = DecodeAuxValveCommand(MakeFrame(0x0CFE3019, true, {0, 0xFC, 0x31, 0x00, 0xFB}));
  ASSERT_TRUE(special.ok) << special.reason;
  EXPECT_FALSE(special.value.extended_port_flow_pct.has_value());
}

TEST(AuxValveCommand, ValveNumberAbove15IsABug) {
  AuxValveCommand m;
  m.valve_number = 16;
  EXPECT_THROW(Encode(m, kEcuSa), std::logic_error);
}

TEST(AuxValveEstimatedFlow, EncodesOffsetFlowsAndState) {
  AuxValveEstimatedFlow m;
  m.extend_flow_pct = 30.0;  // 30 + 125 = 155 = 0x9B
  m.retract_flow_pct = 0.0;  // 125 = 0x7D
  m.state = ValveState::kExtend;
  EXPECT_FRAME_EQ(Encode(m, kValveActuatorBaseAddress),
                  MakeFrame(0x0CFE1080, true, {0x9B, 0x7D, 0x31, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(AuxValveEstimatedFlow, ClampsAndRoundTrips) {
  AuxValveEstimatedFlow m;
  m.valve_number = 1;
  m.extend_flow_pct = 200.0;
  m.retract_flow_pct = -200.0;
  m.state = ValveState::kBlock;
  m.fail_safe_mode = FailSafeMode::kFloat;
  m.limit_status_raw = 0x1F;
  const Frame f = Encode(m, kValveActuatorBaseAddress + 1);
  EXPECT_EQ(f.id, 0x0CFE1181u);
  EXPECT_EQ(f.data[0], 250);
  EXPECT_EQ(f.data[1], 0);
  EXPECT_EQ(f.data[2], 0x70);
  EXPECT_EQ(f.data[3], 0x1F);
  const auto d = DecodeAuxValveEstimatedFlow(f);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.value.valve_number, 1);
  EXPECT_DOUBLE_EQ(*d.value.extend_flow_pct, 125.0);
  EXPECT_DOUBLE_EQ(*d.value.retract_flow_pct, -125.0);
  EXPECT_EQ(d.value.fail_safe_mode, FailSafeMode::kFloat);
  EXPECT_EQ(d.value.limit_status_raw, 0x1F);
}

TEST(AuxValveEstimatedFlow, NotAvailableFlowDecodesEmpty) {
  const auto d = DecodeAuxValveEstimatedFlow(MakeFrame(0x0CFE1080, true, {0xFF, 0xFB, 0x30, 0xFF}));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_FALSE(d.value.extend_flow_pct.has_value());
  EXPECT_FALSE(d.value.retract_flow_pct.has_value());
}

// --- 10. Network management --------------------------------------------------------------------
Name SampleName() {
  Name n;
  n.identity_number = 0x1ABCDE;
  n.manufacturer_code = 0x2C5;
  n.ecu_instance = 5;
  n.function_instance = 0x11;
  n.function = 0x82;
  n.device_class = 0x47;
  n.device_class_instance = 9;
  n.industry_group = kIndustryGroupAgricultural;
  n.self_configurable_address = true;
  return n;
}

TEST(AddressClaimed, PacksNameLittleEndian) {
  // byte 2 = identity bits 16-20 (0x1A) | manufacturer bits 0-2 (5) << 5 = 0xBA;
  // byte 3 = manufacturer >> 3 = 0x58; byte 4 = 5 | 0x11 << 3 = 0x8D; byte 5 = 0x82;
  // byte 6 = reserved 0 | 0x47 << 1 = 0x8E; byte 7 = 9 | 2 << 4 | 1 << 7 = 0xA9.
  EXPECT_EQ(EncodeName(SampleName()), 0xA98E828D58BABCDEull);
  EXPECT_FRAME_EQ(Encode(AddressClaimed{SampleName()}, kEcuSa),
                  MakeFrame(0x18EEFF19, true, {0xDE, 0xBC, 0xBA, 0x58, 0x8D, 0x82, 0x8E, 0xA9}));
}

TEST(AddressClaimed, ReservedBit48IsZeroInEveryNameWeSendAndKeptAsFoundInForeignOnes) {
  // ISO 11783-5: bit 48 of the NAME is reserved and sent as 0 (it was sent as 1).
  EXPECT_EQ(EncodeName(Name{}) >> 48 & 1, 0u);
  Name ours = SampleName();
  ours.reserved = true;
  EXPECT_THROW(ValidateName(ours), ConfigError);
  // A foreign NAME with the bit set decodes and re-encodes unchanged (contention compares it).
  const std::uint64_t foreign = EncodeName(SampleName()) | std::uint64_t{1} << 48;
  EXPECT_TRUE(DecodeName(foreign).reserved);
  EXPECT_EQ(EncodeName(DecodeName(foreign)), foreign);
}

TEST(AddressClaimed, RoundTripsEveryField) {
  const auto d = DecodeAddressClaimed(Encode(AddressClaimed{SampleName()}, kNullAddress));
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.value.name, SampleName());
  EXPECT_EQ(DecodeName(0), (Name{.reserved = false, .industry_group = 0}));
}

TEST(AddressClaimed, LowerNameWins) {
  Name a = SampleName();
  Name b = SampleName();
  b.identity_number += 1;
  EXPECT_TRUE(NameWins(a, b));
  EXPECT_FALSE(NameWins(b, a));
  b = SampleName();
  b.self_configurable_address = false;  // the top bit decides first
  EXPECT_TRUE(NameWins(b, a));
}

TEST(AddressClaimed, ValidateNameNamesTheField) {
  Name n = SampleName();
  n.device_class = 0x80;
  try {
    ValidateName(n);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("name.device_class = 128"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EncodeName(n), std::logic_error);
  EXPECT_NO_THROW(ValidateName(SampleName()));
}

TEST(Request, CarriesPgnLsbFirst) {
  EXPECT_FRAME_EQ(Encode(Request{kAddressClaimedPgn}, kEcuSa),
                  MakeFrame(0x18EAFF19, true, {0x00, 0xEE, 0x00}));
  const Frame f = Encode(Request{129025}, kEcuSa, kGnssSa);  // 0x01F801
  EXPECT_FRAME_EQ(f, MakeFrame(0x18EA1D19, true, {0x01, 0xF8, 0x01}));
  const auto d = DecodeRequest(f);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.value.requested_pgn, 129025u);
}

TEST(Request, RejectsPgnWiderThan18Bits) {
  EXPECT_FALSE(DecodeRequest(MakeFrame(0x18EAFF19, true, {0x00, 0x00, 0x04})).ok);
}

// --- Rejections common to every decoder --------------------------------------------------------
struct Codec {
  const char* name;
  Frame good;
  std::uint8_t min_dlc;
  std::function<DecodeResult<bool>(const Frame&)> decode;
};

template <typename T>
std::function<DecodeResult<bool>(const Frame&)> Wrap(DecodeResult<T> (*decode)(const Frame&)) {
  return [decode](const Frame& f) {
    const auto r = decode(f);
    return DecodeResult<bool>{r.ok, r.ok, r.reason};
  };
}

std::vector<Codec> AllCodecs() {
  return {
      {"GNSS", Encode(GnssPositionRapidUpdate{1.0, 2.0}, kGnssSa), 8,
       Wrap(&DecodeGnssPositionRapidUpdate)},
      {"Speed", Encode(Speed{}, kGnssSa), 7, Wrap(&DecodeSpeed)},
      {"Heading", Encode(VesselHeading{}, kGnssSa), 8, Wrap(&DecodeVesselHeading)},
      {"Attitude", Encode(Attitude{}, kGnssSa), 7, Wrap(&DecodeAttitude)},
      {"TargetAngle", Encode(TargetAngle{}), 3, Wrap(&DecodeTargetAngle)},
      {"WheelAngle", Encode(SteeredWheelAngle{}), 2, Wrap(&DecodeSteeredWheelAngle)},
      {"GuidanceCommand", Encode(GuidanceSystemCommand{}, kTrackerSa, kEcuSa), 3,
       Wrap(&DecodeGuidanceSystemCommand)},
      {"MachineStatus", Encode(GuidanceMachineStatus{}, kEcuSa), 5,
       Wrap(&DecodeGuidanceMachineStatus)},
      {"ValveCommand", Encode(AuxValveCommand{}, kEcuSa), 5, Wrap(&DecodeAuxValveCommand)},
      {"EstimatedFlow", Encode(AuxValveEstimatedFlow{}, 0x80), 4,
       Wrap(&DecodeAuxValveEstimatedFlow)},
      {"AddressClaimed", Encode(AddressClaimed{}, kEcuSa), 8, Wrap(&DecodeAddressClaimed)},
      {"Request", Encode(Request{}, kEcuSa), 3, Wrap(&DecodeRequest)},
  };
}

TEST(Decoders, AcceptTheirOwnEncoding) {
  for (const Codec& c : AllCodecs()) {
    const auto r = c.decode(c.good);
    EXPECT_TRUE(r.ok) << c.name << ": " << r.reason;
  }
}

TEST(Decoders, RejectWrongIdentifierFormat) {
  for (const Codec& c : AllCodecs()) {
    Frame f = c.good;
    f.extended = !f.extended;
    if (!f.extended) f.id &= kStandardIdMask;
    const auto r = c.decode(f);
    EXPECT_FALSE(r.ok) << c.name;
    EXPECT_STRNE(r.reason, "") << c.name;
  }
}

TEST(Decoders, RejectWrongIdOrPgn) {
  for (const Codec& c : AllCodecs()) {
    Frame f = c.good;
    // Another PF (and, for 11-bit frames, another id) with everything else unchanged.
    f.id = f.extended ? (f.id ^ 0x00400000u) : (f.id ^ 0x001u);
    const auto r = c.decode(f);
    EXPECT_FALSE(r.ok) << c.name;
    EXPECT_STREQ(r.reason, f.extended ? "wrong PGN" : "wrong identifier") << c.name;
  }
}

TEST(Decoders, RejectShortAndOversizedDlc) {
  for (const Codec& c : AllCodecs()) {
    Frame f = c.good;
    f.dlc = static_cast<std::uint8_t>(c.min_dlc - 1);
    EXPECT_STREQ(c.decode(f).reason, "DLC shorter than the message layout") << c.name;
    f.dlc = c.min_dlc;
    EXPECT_TRUE(c.decode(f).ok) << c.name;
    f.dlc = 9;
    EXPECT_STREQ(c.decode(f).reason, "DLC above 8") << c.name;
  }
}

TEST(Decoders, AcceptAnyDestinationOfPdu1Messages) {
  // Whether a PDU1 frame is for this node is the node's decision, not the codec's.
  Frame f = Encode(GuidanceSystemCommand{}, kTrackerSa, 0x42);
  EXPECT_TRUE(DecodeGuidanceSystemCommand(f).ok);
  EXPECT_EQ(DestinationOf(f.id), 0x42);
}

TEST(MessageSpecs, TableMatchesEncoders) {
  EXPECT_EQ(kMessageSpecs[6].id_or_pgn, PgnOf(Encode(GuidanceSystemCommand{}, 1, 2).id));
  EXPECT_EQ(kMessageSpecs[6].priority, PriorityOf(Encode(GuidanceSystemCommand{}, 1, 2).id));
  const std::vector<Codec> codecs = AllCodecs();
  ASSERT_EQ(codecs.size(), kMessageSpecs.size());
  for (std::size_t i = 0; i < codecs.size(); ++i) {
    const MessageSpec& s = kMessageSpecs[i];
    const Frame& f = codecs[i].good;
    EXPECT_EQ(s.extended, f.extended) << s.name;
    EXPECT_EQ(s.dlc, f.dlc) << s.name;
    if (s.extended) {
      EXPECT_EQ(s.id_or_pgn, PgnOf(f.id)) << s.name;
      EXPECT_EQ(s.priority, PriorityOf(f.id)) << s.name;
    } else {
      EXPECT_EQ(s.id_or_pgn, f.id) << s.name;
    }
  }
}

}  // namespace
}  // namespace ehsteer::can
