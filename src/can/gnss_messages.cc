#include "can/gnss_messages.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "can/message_codec.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::can {

using namespace codec;

namespace {

// N2K signed angle fields of 1e-4 rad.
std::int64_t AngleToRaw(const std::optional<double>& rad) {
  return OptionalToRaw(rad, kAngleResolutionRad, 0.0, kN2kI16Min, kN2kI16Max, kN2kI16Na);
}

std::optional<double> AngleFromRaw(std::int16_t raw) {
  return OptionalFromRaw(raw, kN2kI16Max, kAngleResolutionRad, 0.0);
}

/// A 1e-4 rad field within [-pi, pi] (31416 = pi rounded), or one of its special codes.
bool AngleRawInPi(std::int16_t raw) {
  constexpr std::int16_t kPiRaw = 31416;
  return raw > kN2kI16Max || (raw >= -kPiRaw && raw <= kPiRaw);
}

}  // namespace

double YawFromHeading(double heading_rad) { return WrapToPi(kPi / 2.0 - heading_rad); }

double HeadingFromYaw(double yaw_rad) {
  double h = std::fmod(kPi / 2.0 - yaw_rad, kTwoPi);
  if (h < 0.0) h += kTwoPi;
  if (h >= kTwoPi) h -= kTwoPi;
  return h;
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const GnssPositionRapidUpdate& msg, std::uint8_t source, std::uint8_t priority) {
  Frame f = MakeExtended(priority, kGnssPositionPgn, source, kGlobalAddress, 8);
  // Clamping to the physical domain first keeps clamped values far from the special codes.
  constexpr std::int64_t kLatRawMax = 900'000'000;
  constexpr std::int64_t kLonRawMax = 1'800'000'000;
  PutU32(f, 0,
         OptionalToRaw(msg.latitude_deg, kLatLonResolutionDeg, 0.0, -kLatRawMax, kLatRawMax,
                       kN2kI32Na));
  PutU32(f, 4,
         OptionalToRaw(msg.longitude_deg, kLatLonResolutionDeg, 0.0, -kLonRawMax, kLonRawMax,
                       kN2kI32Na));
  return f;
}

DecodeResult<GnssPositionRapidUpdate> DecodeGnssPositionRapidUpdate(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kGnssPositionPgn, 8)) {
    return Reject<GnssPositionRapidUpdate>(why);
  }
  // Range checks: a receiver that sends a latitude beyond the poles is broken, not "somewhere".
  constexpr std::int32_t kLatRawMax = 900'000'000, kLonRawMax = 1'800'000'000;
  const std::int32_t lat = GetI32(frame, 0), lon = GetI32(frame, 4);
  if (lat <= kN2kI32Max && (lat < -kLatRawMax || lat > kLatRawMax)) {
    return Reject<GnssPositionRapidUpdate>("latitude outside -90..90 deg");
  }
  if (lon <= kN2kI32Max && (lon < -kLonRawMax || lon > kLonRawMax)) {
    return Reject<GnssPositionRapidUpdate>("longitude outside -180..180 deg");
  }
  GnssPositionRapidUpdate msg;
  msg.latitude_deg = OptionalFromRaw(GetI32(frame, 0), kN2kI32Max, kLatLonResolutionDeg, 0.0);
  msg.longitude_deg = OptionalFromRaw(GetI32(frame, 4), kN2kI32Max, kLatLonResolutionDeg, 0.0);
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const Speed& msg, std::uint8_t source, std::uint8_t priority) {
  Frame f = MakeExtended(priority, kSpeedPgn, source, kGlobalAddress, 8);
  f.data[0] = msg.sid;
  PutU16(f, 1,
         OptionalToRaw(msg.water_speed_m_s, kSpeedResolutionMPerS, 0.0, 0, kN2kU16Max, kN2kU16Na));
  PutU16(f, 3,
         OptionalToRaw(msg.ground_speed_m_s, kSpeedResolutionMPerS, 0.0, 0, kN2kU16Max, kN2kU16Na));
  f.data[5] = msg.water_reference_type;
  f.data[6] = static_cast<std::uint8_t>(0xF0 | FitBits(msg.speed_direction, 4));
  return f;
}

DecodeResult<Speed> DecodeSpeed(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kSpeedPgn, 7)) return Reject<Speed>(why);
  Speed msg;
  msg.sid = frame.data[0];
  msg.water_speed_m_s = OptionalFromRaw(GetU16(frame, 1), kN2kU16Max, kSpeedResolutionMPerS, 0.0);
  msg.ground_speed_m_s = OptionalFromRaw(GetU16(frame, 3), kN2kU16Max, kSpeedResolutionMPerS, 0.0);
  msg.water_reference_type = frame.data[5];
  msg.speed_direction = static_cast<std::uint8_t>(frame.data[6] & 0x0F);
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const VesselHeading& msg, std::uint8_t source, std::uint8_t priority) {
  Frame f = MakeExtended(priority, kVesselHeadingPgn, source, kGlobalAddress, 8);
  f.data[0] = msg.sid;
  std::int64_t heading_raw = kN2kU16Na;
  if (msg.yaw_rad && std::isfinite(*msg.yaw_rad)) {
    heading_raw = std::llround(HeadingFromYaw(*msg.yaw_rad) / kAngleResolutionRad);
    if (heading_raw >= kHeadingRawFullTurn) heading_raw = 0;
  }
  PutU16(f, 1, heading_raw);
  PutU16(f, 3, AngleToRaw(Negate(msg.deviation_rad)));
  PutU16(f, 5, AngleToRaw(Negate(msg.variation_rad)));
  f.data[7] = static_cast<std::uint8_t>(0xFC | FitBits(Raw(msg.reference), 2));
  return f;
}

DecodeResult<VesselHeading> DecodeVesselHeading(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kVesselHeadingPgn, 8)) {
    return Reject<VesselHeading>(why);
  }
  const std::uint16_t heading_raw = GetU16(frame, 1);
  if (heading_raw <= kN2kU16Max && heading_raw >= kHeadingRawFullTurn) {
    return Reject<VesselHeading>("heading outside 0..2 pi");
  }
  if (!AngleRawInPi(GetI16(frame, 3)) || !AngleRawInPi(GetI16(frame, 5))) {
    return Reject<VesselHeading>("deviation or variation outside -pi..pi");
  }
  VesselHeading msg;
  msg.sid = frame.data[0];
  const auto heading = OptionalFromRaw(GetU16(frame, 1), kN2kU16Max, kAngleResolutionRad, 0.0);
  if (heading) msg.yaw_rad = YawFromHeading(*heading);
  msg.deviation_rad = Negate(AngleFromRaw(GetI16(frame, 3)));
  msg.variation_rad = Negate(AngleFromRaw(GetI16(frame, 5)));
  msg.reference = static_cast<HeadingReference>(frame.data[7] & 0x03);
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const Attitude& msg, std::uint8_t source, std::uint8_t priority) {
  Frame f = MakeExtended(priority, kAttitudePgn, source, kGlobalAddress, 8);
  f.data[0] = msg.sid;
  std::optional<double> wire_yaw;
  if (msg.yaw_rad && std::isfinite(*msg.yaw_rad)) {
    wire_yaw = WrapToPi(HeadingFromYaw(*msg.yaw_rad));
  }
  PutU16(f, 1, AngleToRaw(wire_yaw));
  PutU16(f, 3, AngleToRaw(Negate(msg.pitch_rad)));
  PutU16(f, 5, AngleToRaw(msg.roll_rad));
  return f;
}

DecodeResult<Attitude> DecodeAttitude(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kAttitudePgn, 7)) return Reject<Attitude>(why);
  if (!AngleRawInPi(GetI16(frame, 1)) || !AngleRawInPi(GetI16(frame, 3)) || !AngleRawInPi(GetI16(frame, 5))) {
    return Reject<Attitude>("yaw, pitch or roll outside -pi..pi");
  }
  Attitude msg;
  msg.sid = frame.data[0];
  const auto wire_yaw = AngleFromRaw(GetI16(frame, 1));
  if (wire_yaw) msg.yaw_rad = YawFromHeading(*wire_yaw);
  msg.pitch_rad = Negate(AngleFromRaw(GetI16(frame, 3)));
  msg.roll_rad = AngleFromRaw(GetI16(frame, 5));
  return Accept(msg);
}

}  // namespace ehsteer::can
