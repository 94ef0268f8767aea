// Frame descriptions: every message, encoded by the codecs of messages.h, is described with its
// name, addressing and field values; unknown identifiers and rejected payloads are shown raw.
#include "can/decode.h"

#include <gtest/gtest.h>

#include <string>

#include "can/messages.h"
#include "can/test/test_frames.h"
#include "common/units.h"

namespace ehsteer::can {
namespace {

using test::MakeFrame;

constexpr double kValueTolerance = 1e-9;
constexpr double kAngleToleranceDeg = 0.01;  // 1e-4 rad on the wire is 0.0057 deg

const DecodedField& FieldNamed(const FrameDescription& d, const std::string& name) {
  for (const DecodedField& f : d.fields) {
    if (f.name == name) return f;
  }
  static const DecodedField kMissing{"<missing>", "", "", std::nullopt, false};
  ADD_FAILURE() << "no field " << name << " in " << FormatDescription(d);
  return kMissing;
}

TEST(DecodeFrame, AuxValveCommandReadsLikeTheDatabase) {
  const Frame f = Encode(AuxValveCommandFromSetPoint(100), 0x19);
  const FrameDescription d = DecodeFrame(f);
  EXPECT_EQ(d.kind, FrameKind::kDecoded);
  EXPECT_EQ(d.name, "Auxiliary Valve Command valve 0");
  EXPECT_EQ(d.pgn, kAuxValveCommandPgnBase);
  EXPECT_EQ(d.priority, 3);
  EXPECT_EQ(d.source, 0x19);
  EXPECT_EQ(d.destination, kGlobalAddress);
  EXPECT_NEAR(*FieldNamed(d, "flow").number, 40.0, kValueTolerance);
  EXPECT_EQ(FieldNamed(d, "flow").unit, "%");
  EXPECT_EQ(FieldNamed(d, "").value, "extend");
  EXPECT_EQ(FieldNamed(d, "fail-safe").value, "block");
  EXPECT_FALSE(FieldNamed(d, "extended-flow").number.has_value());
  EXPECT_EQ(DescribeFrame(f),
            "Auxiliary Valve Command valve 0  0x19 -> global  flow 40.0 % extend fail-safe block");
}

TEST(DecodeFrame, AuxValveCommandShowsValveNumberAndExtendedFlow) {
  AuxValveCommand cmd = AuxValveCommandFromSetPoint(-50, 3, FailSafeMode::kFloat);
  cmd.extended_port_flow_pct = 20.0;
  const FrameDescription d = DecodeFrame(Encode(cmd, 0x19));
  EXPECT_EQ(d.name, "Auxiliary Valve Command valve 3");
  EXPECT_EQ(d.pgn, kAuxValveCommandPgnBase + 3);
  EXPECT_EQ(FieldNamed(d, "").value, "retract");
  EXPECT_EQ(FieldNamed(d, "fail-safe").value, "float");
  EXPECT_NEAR(*FieldNamed(d, "extended-flow").number, 20.0, kExtendedPortFlowResolutionPct);
  EXPECT_NE(FormatDescription(d).find("extended-flow 20.0000 %"), std::string::npos);
}

TEST(DecodeFrame, AuxValveEstimatedFlowFromTheActuator) {
  AuxValveEstimatedFlow msg;
  msg.extend_flow_pct = 30.0;
  msg.retract_flow_pct = std::nullopt;
  msg.state = ValveState::kExtend;
  msg.limit_status_raw = 0x05;
  const FrameDescription d = DecodeFrame(Encode(msg, 0x80));
  EXPECT_EQ(d.kind, FrameKind::kDecoded);
  EXPECT_EQ(d.name, "Auxiliary Valve Estimated Flow valve 0");
  EXPECT_EQ(d.pgn, kAuxValveEstimatedFlowPgnBase);
  EXPECT_EQ(d.source, 0x80);
  EXPECT_NEAR(*FieldNamed(d, "extend-flow").number, 30.0, kValueTolerance);
  EXPECT_EQ(FieldNamed(d, "retract-flow").value, "n/a");
  EXPECT_EQ(FieldNamed(d, "limit").value, "0x05");
  EXPECT_EQ(DescribeFrame(Encode(msg, 0x80)),
            "Auxiliary Valve Estimated Flow valve 0  0x80 -> global  extend-flow 30 % "
            "retract-flow n/a extend fail-safe block limit 0x05");
}

TEST(DecodeFrame, TargetAngleHasNoAddressing) {
  const Frame f = Encode(TargetAngle{true, -2.5});
  const FrameDescription d = DecodeFrame(f);
  EXPECT_EQ(d.kind, FrameKind::kDecoded);
  EXPECT_EQ(d.name, "Target Angle");
  EXPECT_FALSE(d.pgn.has_value());
  EXPECT_FALSE(d.source.has_value());
  EXPECT_NEAR(*FieldNamed(d, "target").number, -2.5, kValueTolerance);
  EXPECT_EQ(DescribeFrame(f), "Target Angle  auto-steer on target -2.50 deg");
}

TEST(DecodeFrame, SteeredWheelAngleAndItsNotAvailableCode) {
  EXPECT_EQ(DescribeFrame(Encode(SteeredWheelAngle{12.34})),
            "Primary Steered Wheel Angle  angle 12.34 deg");
  const FrameDescription na = DecodeFrame(Encode(SteeredWheelAngle{std::nullopt}));
  EXPECT_EQ(na.kind, FrameKind::kDecoded);
  EXPECT_EQ(FieldNamed(na, "angle").value, "n/a");
  EXPECT_FALSE(FieldNamed(na, "angle").number.has_value());
}

TEST(DecodeFrame, GuidanceSystemCommandIsAddressedToTheEcu) {
  const Frame f =
      Encode(GuidanceSystemCommand{10.0, CurvatureCommandStatus::kIntendedForSteering}, 0x1C, 0x19);
  const FrameDescription d = DecodeFrame(f);
  EXPECT_EQ(d.name, "Guidance System Command");
  EXPECT_EQ(d.pgn, kGuidanceSystemCommandPgn);
  EXPECT_EQ(d.source, 0x1C);
  EXPECT_EQ(d.destination, 0x19);
  EXPECT_NEAR(*FieldNamed(d, "curvature").number, 10.0, kValueTolerance);
  EXPECT_EQ(FieldNamed(d, "status").value, "for-steering");
  EXPECT_EQ(DescribeFrame(f),
            "Guidance System Command  0x1C -> 0x19  curvature 10.00 1/km status for-steering");
}

TEST(DecodeFrame, GuidanceMachineStatusListsEveryStatus) {
  GuidanceMachineStatus msg;
  msg.estimated_curvature_per_km = -4.0;
  msg.steering_system_readiness = TwoBitStatus::kYes;
  msg.exit_reason = GuidanceExitReason::kRemoteCommandTimeout;
  msg.guidance_limit_status = GuidanceLimitStatus::kNotLimited;
  const FrameDescription d = DecodeFrame(Encode(msg, 0x19));
  EXPECT_EQ(d.name, "Guidance Machine Status");
  EXPECT_NEAR(*FieldNamed(d, "curvature").number, -4.0, kValueTolerance);
  EXPECT_EQ(FieldNamed(d, "ready").value, "yes");
  EXPECT_EQ(FieldNamed(d, "lockout").value, "n/a");
  EXPECT_EQ(FieldNamed(d, "limit").value, "not-limited");
  EXPECT_EQ(FieldNamed(d, "exit").value, "remote-command-timeout");
  EXPECT_EQ(*FieldNamed(d, "exit").number, 5.0);
}

TEST(DecodeFrame, GnssPosition) {
  const FrameDescription d =
      DecodeFrame(Encode(GnssPositionRapidUpdate{37.4567891, std::nullopt}, 0x1D));
  EXPECT_EQ(d.name, "GNSS Position Rapid Update");
  EXPECT_EQ(d.pgn, kGnssPositionPgn);
  EXPECT_EQ(d.priority, 2);
  EXPECT_EQ(FieldNamed(d, "lat").value, "37.4567891");
  EXPECT_EQ(FieldNamed(d, "lat").unit, "deg");
  EXPECT_EQ(FieldNamed(d, "lon").value, "n/a");
}

TEST(DecodeFrame, SpeedOverGround) {
  Speed msg;
  msg.sid = 7;
  msg.ground_speed_m_s = 2.5;
  const FrameDescription d = DecodeFrame(Encode(msg, 0x1D));
  EXPECT_EQ(d.name, "Speed");
  EXPECT_NEAR(*FieldNamed(d, "ground").number, 2.5, kValueTolerance);
  EXPECT_EQ(FieldNamed(d, "ground").unit, "m/s");
  EXPECT_EQ(FieldNamed(d, "water").value, "n/a");
  EXPECT_EQ(*FieldNamed(d, "sid").number, 7.0);
}

TEST(DecodeFrame, VesselHeadingGivesWireHeadingAndEnuYaw) {
  VesselHeading msg;
  msg.yaw_rad = 0.0;  // east: heading 90 deg
  const FrameDescription d = DecodeFrame(Encode(msg, 0x1D));
  EXPECT_EQ(d.name, "Vessel Heading");
  EXPECT_NEAR(*FieldNamed(d, "heading").number, 90.0, kAngleToleranceDeg);
  EXPECT_NEAR(*FieldNamed(d, "yaw").number, 0.0, kAngleToleranceDeg);
  EXPECT_EQ(FieldNamed(d, "ref").value, "true");
  EXPECT_EQ(FieldNamed(d, "deviation").value, "n/a");
}

TEST(DecodeFrame, AttitudeInDegrees) {
  Attitude msg;
  msg.pitch_rad = DegToRad(2.0);
  msg.roll_rad = DegToRad(-1.0);
  const FrameDescription d = DecodeFrame(Encode(msg, 0x1D));
  EXPECT_EQ(d.name, "Attitude");
  EXPECT_NEAR(*FieldNamed(d, "pitch").number, 2.0, kAngleToleranceDeg);
  EXPECT_NEAR(*FieldNamed(d, "roll").number, -1.0, kAngleToleranceDeg);
  EXPECT_EQ(FieldNamed(d, "yaw").value, "n/a");
}

TEST(DecodeFrame, AddressClaimedShowsTheName) {
  Name name;
  name.identity_number = 1234;
  name.manufacturer_code = 77;
  name.function = 130;
  name.self_configurable_address = true;
  const FrameDescription d = DecodeFrame(Encode(AddressClaimed{name}, 0x19));
  EXPECT_EQ(d.name, "Address Claimed");
  EXPECT_EQ(d.priority, 6);
  EXPECT_EQ(d.destination, kGlobalAddress);
  EXPECT_EQ(*FieldNamed(d, "identity").number, 1234.0);
  EXPECT_EQ(*FieldNamed(d, "manufacturer").number, 77.0);
  EXPECT_EQ(*FieldNamed(d, "function").number, 130.0);
  EXPECT_EQ(*FieldNamed(d, "industry-group").number, 2.0);
  EXPECT_EQ(FieldNamed(d, "self-configurable").value, "yes");
  EXPECT_EQ(FieldNamed(d, "NAME").value, fmt::format("0x{:016X}", EncodeName(name)));
}

TEST(DecodeFrame, CannotClaimComesFromTheNullAddress) {
  const std::string s = DescribeFrame(Encode(AddressClaimed{}, kNullAddress));
  EXPECT_EQ(s.rfind("Address Claimed  null -> global", 0), 0u) << s;
}

TEST(DecodeFrame, RequestNamesTheRequestedMessage) {
  const Frame f = Encode(Request{kAddressClaimedPgn}, 0x19, 0x80);
  const FrameDescription d = DecodeFrame(f);
  EXPECT_EQ(d.name, "Request");
  EXPECT_EQ(d.destination, 0x80);
  EXPECT_EQ(*FieldNamed(d, "requested PGN").number, 60928.0);
  EXPECT_EQ(DescribeFrame(f), "Request  0x19 -> 0x80  requested PGN 60928 (Address Claimed)");
}

TEST(DecodeFrame, UnknownExtendedIdShowsJ1939HeaderAndRawBytes) {
  const Frame f = MakeFrame(0x0CF00400, true, {0x01, 0x02, 0x03});  // EEC1 from 0x00
  const FrameDescription d = DecodeFrame(f);
  EXPECT_EQ(d.kind, FrameKind::kUnknown);
  EXPECT_EQ(d.name, "unknown");
  EXPECT_EQ(d.pgn, 61444u);
  EXPECT_TRUE(d.fields.empty());
  EXPECT_EQ(DescribeFrame(f), "unknown  PGN 61444 (0x0F004) prio 3  0x00 -> global  raw 01 02 03");
}

TEST(DecodeFrame, UnknownStandardIdAndEmptyFrame) {
  EXPECT_EQ(DescribeFrame(MakeFrame(0x123, false, {0xAB})), "unknown  11-bit id 0x123  raw AB");
  EXPECT_EQ(DescribeFrame(MakeFrame(0x7FF, false, {})), "unknown  11-bit id 0x7FF  raw (no data)");
}

TEST(DecodeFrame, TargetAngleIdInA29BitFrameIsNotTargetAngle) {
  EXPECT_EQ(DecodeFrame(MakeFrame(0x600, true, {0x01, 0x00, 0x00})).kind, FrameKind::kUnknown);
}

TEST(DecodeFrame, ShortFrameOfAKnownIdIsMalformedWithTheReason) {
  const FrameDescription d = DecodeFrame(MakeFrame(kSteeredWheelAngleId, false, {0x00}));
  EXPECT_EQ(d.kind, FrameKind::kMalformed);
  EXPECT_EQ(d.name, "Primary Steered Wheel Angle");
  EXPECT_EQ(d.reason, "DLC shorter than the message layout");
  EXPECT_TRUE(d.fields.empty());
  EXPECT_EQ(FormatDescription(d),
            "Primary Steered Wheel Angle  malformed: DLC shorter than the message layout  raw 00");
}

TEST(DecodeFrame, RejectedPayloadOfAValveCommandIsMalformed) {
  Frame f = Encode(AuxValveCommandFromSetPoint(10), 0x19);
  f.data[0] = 251;  // above 100 %
  const std::string s = DescribeFrame(f);
  EXPECT_EQ(s,
            "Auxiliary Valve Command valve 0  0x19 -> global  malformed: port flow command above "
            "250 (100 %)  raw FB FC 31 FF FF FF FF FF");
}

TEST(DecodeFrame, TargetAngleWithAnUndefinedModeIsMalformed) {
  const FrameDescription d = DecodeFrame(MakeFrame(kTargetAngleId, false, {0x02, 0x00, 0x00}));
  EXPECT_EQ(d.kind, FrameKind::kMalformed);
  EXPECT_FALSE(d.reason.empty());
}

TEST(DecodeFrame, EveryMessageOfTheTimingTableIsKnown) {
  for (const MessageSpec& spec : kMessageSpecs) {
    Frame f;
    f.extended = spec.extended;
    f.id = spec.extended ? ComposeId(spec.priority, spec.id_or_pgn, 0x19, 0x80) : spec.id_or_pgn;
    f.dlc = spec.dlc;
    f.data.fill(0x00);
    const FrameDescription d = DecodeFrame(f);
    EXPECT_NE(d.kind, FrameKind::kUnknown) << spec.name;
    EXPECT_EQ(d.name.rfind(spec.name, 0), 0u) << d.name;
  }
}

TEST(DecodeFrame, AddressesAreHexExceptTheSpecialOnes) {
  EXPECT_EQ(FormatAddress(0x19), "0x19");
  EXPECT_EQ(FormatAddress(kGlobalAddress), "global");
  EXPECT_EQ(FormatAddress(kNullAddress), "null");
}

}  // namespace
}  // namespace ehsteer::can
