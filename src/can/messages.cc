#include "can/messages.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::can {
namespace {

// NMEA 2000 special codes sit at the top of a field: NA = max, and the two below it are kept
// free as well (see the header), so the largest value a clamp may produce is max - 3.
constexpr std::int64_t kN2kU16Na = 0xFFFF;
constexpr std::int64_t kN2kU16Max = 0xFFFC;
constexpr std::int64_t kN2kI16Na = 0x7FFF;
constexpr std::int64_t kN2kI16Max = 0x7FFC;
constexpr std::int64_t kN2kI16Min = -0x8000;
constexpr std::int64_t kN2kI32Na = 0x7FFFFFFF;
constexpr std::int64_t kN2kI32Max = 0x7FFFFFFC;
constexpr std::int64_t kJ1939U16Max = 0xFAFF;
constexpr std::int64_t kJ1939U16Na = 0xFFFF;
constexpr std::int64_t kJ1939U8Na = 0xFF;

constexpr double kTwoPi = 2.0 * kPi;
// Raw heading that equals 2 pi after rounding; it is the same direction as raw 0.
constexpr std::int64_t kHeadingRawFullTurn = 62832;

/// round((value - offset) / resolution) clamped to [lo, hi]; NaN gives nan_raw. Comparing
/// before the integer conversion keeps infinities and huge values away from undefined casts.
std::int64_t ToRaw(double value, double resolution, double offset, std::int64_t lo, std::int64_t hi,
                   std::int64_t nan_raw) {
  if (std::isnan(value)) return nan_raw;
  const double scaled = (value - offset) / resolution;
  if (scaled <= static_cast<double>(lo)) return lo;
  if (scaled >= static_cast<double>(hi)) return hi;
  return std::clamp<std::int64_t>(std::llround(scaled), lo, hi);
}

std::int64_t OptionalToRaw(const std::optional<double>& value, double resolution, double offset,
                           std::int64_t lo, std::int64_t hi, std::int64_t na_raw) {
  return value ? ToRaw(*value, resolution, offset, lo, hi, na_raw) : na_raw;
}

double FromRaw(std::int64_t raw, double resolution, double offset) {
  return static_cast<double>(raw) * resolution + offset;
}

std::optional<double> OptionalFromRaw(std::int64_t raw, std::int64_t max_valid, double resolution,
                                      double offset) {
  if (raw > max_valid) return std::nullopt;
  return FromRaw(raw, resolution, offset);
}

/// A value that does not fit `width` bits becomes the field's all-ones instead of wrapping.
std::uint8_t FitBits(unsigned value, unsigned width) {
  const unsigned all_ones = (1u << width) - 1u;
  return static_cast<std::uint8_t>(std::min(value, all_ones));
}

template <typename E>
unsigned Raw(E e) {
  return static_cast<unsigned>(e);
}

void PutU16(Frame& f, int index, std::int64_t raw) {
  const auto v = static_cast<std::uint16_t>(raw);
  f.data[index] = static_cast<std::uint8_t>(v & 0xFF);
  f.data[index + 1] = static_cast<std::uint8_t>(v >> 8);
}

void PutU32(Frame& f, int index, std::int64_t raw) {
  const auto v = static_cast<std::uint32_t>(raw);
  for (int i = 0; i < 4; ++i) f.data[index + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint16_t GetU16(const Frame& f, int index) {
  return static_cast<std::uint16_t>(f.data[index] | (f.data[index + 1] << 8));
}

std::int16_t GetI16(const Frame& f, int index) {
  return static_cast<std::int16_t>(GetU16(f, index));
}

std::int32_t GetI32(const Frame& f, int index) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(f.data[index + i]) << (8 * i);
  return static_cast<std::int32_t>(v);
}

Frame MakeExtended(std::uint8_t priority, std::uint32_t pgn, std::uint8_t source,
                   std::uint8_t destination, std::uint8_t dlc) {
  Frame f;
  f.id = ComposeId(priority, pgn, source, destination);
  f.extended = true;
  f.dlc = dlc;
  return f;
}

Frame MakeStandard(std::uint32_t id, std::uint8_t dlc) {
  Frame f;
  f.id = id;
  f.extended = false;
  f.dlc = dlc;
  return f;
}

template <typename T>
DecodeResult<T> Reject(const char* reason) {
  DecodeResult<T> r;
  r.ok = false;
  r.reason = reason;
  return r;
}

template <typename T>
DecodeResult<T> Accept(const T& value) {
  DecodeResult<T> r;
  r.ok = true;
  r.value = value;
  return r;
}

const char* CheckDlc(const Frame& f, std::uint8_t min_dlc) {
  if (f.dlc > 8) return "DLC above 8";
  if (f.dlc < min_dlc) return "DLC shorter than the message layout";
  return nullptr;
}

/// nullptr when `f` is a 29-bit frame of `pgn` (any destination) with at least `min_dlc` bytes.
const char* CheckExtended(const Frame& f, std::uint32_t pgn, std::uint8_t min_dlc) {
  if (!f.extended) return "not a 29-bit frame";
  if (f.id > kExtendedIdMask) return "identifier wider than 29 bits";
  if (PgnOf(f.id) != pgn) return "wrong PGN";
  return CheckDlc(f, min_dlc);
}

/// Same for a range of PGNs [first, first + count), used by the per-valve messages.
const char* CheckExtendedRange(const Frame& f, std::uint32_t first, std::uint32_t count,
                               std::uint8_t min_dlc) {
  if (!f.extended) return "not a 29-bit frame";
  if (f.id > kExtendedIdMask) return "identifier wider than 29 bits";
  const std::uint32_t pgn = PgnOf(f.id);
  if (pgn < first || pgn >= first + count) return "wrong PGN";
  return CheckDlc(f, min_dlc);
}

const char* CheckStandard(const Frame& f, std::uint32_t id, std::uint8_t min_dlc) {
  if (f.extended) return "not an 11-bit frame";
  if (f.id != id) return "wrong identifier";
  return CheckDlc(f, min_dlc);
}

/// Maps an angle to (-pi, pi].
double WrapPi(double a) {
  double w = std::remainder(a, kTwoPi);
  if (w <= -kPi) w += kTwoPi;
  return w;
}

// Curvature: internal positive left, wire positive right. `0.0 - x` instead of `-x` keeps
// straight ahead at +0.0 rather than -0.0, which prints less confusingly.
std::int64_t CurvatureToRaw(const std::optional<double>& curvature_left_per_km) {
  if (!curvature_left_per_km) return kJ1939U16Na;
  return ToRaw(0.0 - *curvature_left_per_km, kCurvatureResolutionPerKm, kCurvatureOffsetPerKm, 0,
               kCurvatureRawMax, kJ1939U16Na);
}

std::optional<double> CurvatureFromRaw(std::uint16_t raw) {
  const auto wire =
      OptionalFromRaw(raw, kCurvatureRawMax, kCurvatureResolutionPerKm, kCurvatureOffsetPerKm);
  if (!wire) return std::nullopt;
  return 0.0 - *wire;
}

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

std::optional<double> Negate(const std::optional<double>& v) {
  if (!v) return std::nullopt;
  return 0.0 - *v;
}

}  // namespace

double YawFromHeading(double heading_rad) { return WrapPi(kPi / 2.0 - heading_rad); }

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
         OptionalToRaw(msg.water_speed_mps, kSpeedResolutionMps, 0.0, 0, kN2kU16Max, kN2kU16Na));
  PutU16(f, 3,
         OptionalToRaw(msg.ground_speed_mps, kSpeedResolutionMps, 0.0, 0, kN2kU16Max, kN2kU16Na));
  f.data[5] = msg.water_reference_type;
  f.data[6] = static_cast<std::uint8_t>(0xF0 | FitBits(msg.speed_direction, 4));
  return f;
}

DecodeResult<Speed> DecodeSpeed(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kSpeedPgn, 7)) return Reject<Speed>(why);
  Speed msg;
  msg.sid = frame.data[0];
  msg.water_speed_mps = OptionalFromRaw(GetU16(frame, 1), kN2kU16Max, kSpeedResolutionMps, 0.0);
  msg.ground_speed_mps = OptionalFromRaw(GetU16(frame, 3), kN2kU16Max, kSpeedResolutionMps, 0.0);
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
    wire_yaw = WrapPi(HeadingFromYaw(*msg.yaw_rad));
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

// ---------------------------------------------------------------------------------------------
Frame Encode(const TargetAngle& msg) {
  Frame f = MakeStandard(kTargetAngleId, kTargetAngleDlc);
  const bool valid = !std::isnan(msg.target_angle_deg);
  f.data[0] = (valid && msg.auto_steer_on) ? kTargetAngleModeOn : kTargetAngleModeOff;
  PutU16(f, 1, ToRaw(msg.target_angle_deg, kTargetAngleResolutionDeg, 0.0, -0x8000, 0x7FFF, 0));
  return f;
}

DecodeResult<TargetAngle> DecodeTargetAngle(const Frame& frame) {
  if (const char* why = CheckStandard(frame, kTargetAngleId, kTargetAngleDlc)) {
    return Reject<TargetAngle>(why);
  }
  const std::uint8_t mode = frame.data[0];
  if (mode != kTargetAngleModeOn && mode != kTargetAngleModeOff) {
    return Reject<TargetAngle>("mode byte neither 0x00 (off) nor 0x01 (on)");
  }
  TargetAngle msg;
  msg.auto_steer_on = mode == kTargetAngleModeOn;
  msg.target_angle_deg = FromRaw(GetI16(frame, 1), kTargetAngleResolutionDeg, 0.0);
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const SteeredWheelAngle& msg) {
  Frame f = MakeStandard(kSteeredWheelAngleId, kSteeredWheelAngleDlc);
  PutU16(f, 0,
         OptionalToRaw(msg.wheel_angle_deg, kWheelAngleResolutionDeg, kWheelAngleOffsetDeg, 0,
                       kWheelAngleNotAvailable - 1, kWheelAngleNotAvailable));
  return f;
}

DecodeResult<SteeredWheelAngle> DecodeSteeredWheelAngle(const Frame& frame) {
  if (const char* why = CheckStandard(frame, kSteeredWheelAngleId, kSteeredWheelAngleDlc)) {
    return Reject<SteeredWheelAngle>(why);
  }
  SteeredWheelAngle msg;
  msg.wheel_angle_deg = OptionalFromRaw(GetU16(frame, 0), kWheelAngleNotAvailable - 1,
                                        kWheelAngleResolutionDeg, kWheelAngleOffsetDeg);
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const GuidanceSystemCommand& msg, std::uint8_t source, std::uint8_t destination,
             std::uint8_t priority) {
  Frame f = MakeExtended(priority, kGuidanceSystemCommandPgn, source, destination, 8);
  PutU16(f, 0, CurvatureToRaw(msg.curvature_per_km));
  f.data[2] = static_cast<std::uint8_t>(0xFC | FitBits(Raw(msg.status), 2));
  return f;
}

DecodeResult<GuidanceSystemCommand> DecodeGuidanceSystemCommand(const Frame& frame) {
  if (const char* why =
          CheckExtended(frame, kGuidanceSystemCommandPgn, kGuidanceSystemCommandMinDlc)) {
    return Reject<GuidanceSystemCommand>(why);
  }
  GuidanceSystemCommand msg;
  msg.curvature_per_km = CurvatureFromRaw(GetU16(frame, 0));
  msg.status = static_cast<CurvatureCommandStatus>(frame.data[2] & 0x03);
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const GuidanceMachineStatus& msg, std::uint8_t source, std::uint8_t destination,
             std::uint8_t priority) {
  Frame f = MakeExtended(priority, kGuidanceMachineStatusPgn, source, destination, 8);
  PutU16(f, 0, CurvatureToRaw(msg.estimated_curvature_per_km));
  f.data[2] = static_cast<std::uint8_t>(FitBits(Raw(msg.mechanical_system_lockout), 2) |
                                        FitBits(Raw(msg.steering_system_readiness), 2) << 2 |
                                        FitBits(Raw(msg.steering_input_position_status), 2) << 4 |
                                        FitBits(Raw(msg.request_reset_command_status), 2) << 6);
  f.data[3] = static_cast<std::uint8_t>(0x1F | FitBits(Raw(msg.guidance_limit_status), 3) << 5);
  f.data[4] = static_cast<std::uint8_t>(FitBits(Raw(msg.exit_reason), 6) |
                                        FitBits(Raw(msg.remote_engage_switch_status), 2) << 6);
  return f;
}

DecodeResult<GuidanceMachineStatus> DecodeGuidanceMachineStatus(const Frame& frame) {
  if (const char* why =
          CheckExtended(frame, kGuidanceMachineStatusPgn, kGuidanceMachineStatusMinDlc)) {
    return Reject<GuidanceMachineStatus>(why);
  }
  GuidanceMachineStatus msg;
  msg.estimated_curvature_per_km = CurvatureFromRaw(GetU16(frame, 0));
  const std::uint8_t b3 = frame.data[2];
  msg.mechanical_system_lockout = static_cast<TwoBitStatus>(b3 & 0x03);
  msg.steering_system_readiness = static_cast<TwoBitStatus>((b3 >> 2) & 0x03);
  msg.steering_input_position_status = static_cast<TwoBitStatus>((b3 >> 4) & 0x03);
  msg.request_reset_command_status = static_cast<TwoBitStatus>((b3 >> 6) & 0x03);
  msg.guidance_limit_status = static_cast<GuidanceLimitStatus>((frame.data[3] >> 5) & 0x07);
  msg.exit_reason = static_cast<GuidanceExitReason>(frame.data[4] & 0x3F);
  msg.remote_engage_switch_status = static_cast<TwoBitStatus>((frame.data[4] >> 6) & 0x03);
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
Frame Encode(const AuxValveCommand& msg, std::uint8_t source, std::uint8_t priority) {
  EHSTEER_CHECK(msg.valve_number <= kMaxValveNumber);
  Frame f =
      MakeExtended(priority, kAuxValveCommandPgnBase + msg.valve_number, source, kGlobalAddress, 8);
  f.data[0] = static_cast<std::uint8_t>(
      ToRaw(msg.port_flow_pct, kPortFlowResolutionPct, 0.0, 0, kPortFlowRawMax, 0));
  f.data[1] = static_cast<std::uint8_t>(0xFC | FitBits(msg.resolution_mode, 2));
  f.data[2] = static_cast<std::uint8_t>(FitBits(Raw(msg.state), 4) | 0x30 |
                                        FitBits(Raw(msg.fail_safe_mode), 2) << 6);
  PutU16(f, 3,
         OptionalToRaw(msg.extended_port_flow_pct, kExtendedPortFlowResolutionPct, 0.0, 0,
                       kExtendedPortFlowRawMax, kJ1939U16Na));
  return f;
}

DecodeResult<AuxValveCommand> DecodeAuxValveCommand(const Frame& frame) {
  if (const char* why = CheckExtendedRange(frame, kAuxValveCommandPgnBase, kMaxValveNumber + 1,
                                           kAuxValveCommandMinDlc)) {
    return Reject<AuxValveCommand>(why);
  }
  if (frame.data[0] > kPortFlowRawMax) {
    return Reject<AuxValveCommand>("port flow command above 250 (100 %)");
  }
  const std::uint16_t extended_raw = GetU16(frame, 3);
  if (extended_raw > kExtendedPortFlowRawMax && extended_raw <= kJ1939U16Max) {
    return Reject<AuxValveCommand>("extended port flow above 64000 (100 %)");
  }
  AuxValveCommand msg;
  msg.valve_number = static_cast<std::uint8_t>(PgnOf(frame.id) - kAuxValveCommandPgnBase);
  msg.port_flow_pct = FromRaw(frame.data[0], kPortFlowResolutionPct, 0.0);
  msg.resolution_mode = static_cast<std::uint8_t>(frame.data[1] & 0x03);
  msg.state = static_cast<ValveState>(frame.data[2] & 0x0F);
  msg.fail_safe_mode = static_cast<FailSafeMode>((frame.data[2] >> 6) & 0x03);
  msg.extended_port_flow_pct =
      OptionalFromRaw(extended_raw, kJ1939U16Max, kExtendedPortFlowResolutionPct, 0.0);
  return Accept(msg);
}

AuxValveCommand AuxValveCommandFromSetPoint(int set_point, std::uint8_t valve_number,
                                            FailSafeMode fail_safe) {
  const int clamped = std::clamp(set_point, -kValveSetPointMax, kValveSetPointMax);
  AuxValveCommand cmd;
  cmd.valve_number = valve_number;
  cmd.fail_safe_mode = fail_safe;
  cmd.state =
      clamped > 0 ? ValveState::kExtend : (clamped < 0 ? ValveState::kRetract : ValveState::kBlock);
  cmd.port_flow_pct =
      static_cast<double>(clamped < 0 ? -clamped : clamped) * kPortFlowResolutionPct;
  return cmd;
}

int SetPointOf(const AuxValveCommand& command) {
  const auto counts = static_cast<int>(
      ToRaw(command.port_flow_pct, kPortFlowResolutionPct, 0.0, 0, kPortFlowRawMax, 0));
  switch (command.state) {
    case ValveState::kExtend:
      return counts;
    case ValveState::kRetract:
      return -counts;
    default:
      return 0;
  }
}

Frame Encode(const AuxValveEstimatedFlow& msg, std::uint8_t source, std::uint8_t priority) {
  EHSTEER_CHECK(msg.valve_number <= kMaxValveNumber);
  Frame f = MakeExtended(priority, kAuxValveEstimatedFlowPgnBase + msg.valve_number, source,
                         kGlobalAddress, 8);
  f.data[0] =
      static_cast<std::uint8_t>(OptionalToRaw(msg.extend_flow_pct, kEstimatedFlowResolutionPct,
                                              kEstimatedFlowOffsetPct, 0, 250, kJ1939U8Na));
  f.data[1] =
      static_cast<std::uint8_t>(OptionalToRaw(msg.retract_flow_pct, kEstimatedFlowResolutionPct,
                                              kEstimatedFlowOffsetPct, 0, 250, kJ1939U8Na));
  f.data[2] = static_cast<std::uint8_t>(FitBits(Raw(msg.state), 4) | 0x30 |
                                        FitBits(Raw(msg.fail_safe_mode), 2) << 6);
  f.data[3] = msg.limit_status_raw;
  return f;
}

DecodeResult<AuxValveEstimatedFlow> DecodeAuxValveEstimatedFlow(const Frame& frame) {
  if (const char* why = CheckExtendedRange(frame, kAuxValveEstimatedFlowPgnBase,
                                           kMaxValveNumber + 1, kAuxValveEstimatedFlowMinDlc)) {
    return Reject<AuxValveEstimatedFlow>(why);
  }
  AuxValveEstimatedFlow msg;
  msg.valve_number = static_cast<std::uint8_t>(PgnOf(frame.id) - kAuxValveEstimatedFlowPgnBase);
  msg.extend_flow_pct =
      OptionalFromRaw(frame.data[0], 250, kEstimatedFlowResolutionPct, kEstimatedFlowOffsetPct);
  msg.retract_flow_pct =
      OptionalFromRaw(frame.data[1], 250, kEstimatedFlowResolutionPct, kEstimatedFlowOffsetPct);
  msg.state = static_cast<ValveState>(frame.data[2] & 0x0F);
  msg.fail_safe_mode = static_cast<FailSafeMode>((frame.data[2] >> 6) & 0x03);
  msg.limit_status_raw = frame.data[3];
  return Accept(msg);
}

// ---------------------------------------------------------------------------------------------
namespace {

struct NameField {
  const char* field;
  std::uint64_t value;
  unsigned width;
};

std::array<NameField, 8> NameFields(const Name& n) {
  return {{{"identity_number", n.identity_number, 21},
           {"manufacturer_code", n.manufacturer_code, 11},
           {"ecu_instance", n.ecu_instance, 3},
           {"function_instance", n.function_instance, 5},
           {"function", n.function, 8},
           {"device_class", n.device_class, 7},
           {"device_class_instance", n.device_class_instance, 4},
           {"industry_group", n.industry_group, 3}}};
}

}  // namespace

void ValidateName(const Name& name) {
  for (const NameField& f : NameFields(name)) {
    if (f.value >= (std::uint64_t{1} << f.width)) {
      ThrowConfigError(std::string("name.") + f.field, std::to_string(f.value),
                       "does not fit the NAME field of " + std::to_string(f.width) + " bits");
    }
  }
  if (name.reserved) ThrowConfigError("name.reserved", "1", "bit 48 is reserved and must be 0");
}

std::uint64_t EncodeName(const Name& n) {
  for (const NameField& f : NameFields(n)) EHSTEER_CHECK(f.value < (std::uint64_t{1} << f.width));
  return std::uint64_t{n.identity_number} | std::uint64_t{n.manufacturer_code} << 21 |
         std::uint64_t{n.ecu_instance} << 32 | std::uint64_t{n.function_instance} << 35 |
         std::uint64_t{n.function} << 40 | std::uint64_t{n.reserved} << 48 |
         std::uint64_t{n.device_class} << 49 | std::uint64_t{n.device_class_instance} << 56 |
         std::uint64_t{n.industry_group} << 60 | std::uint64_t{n.self_configurable_address} << 63;
}

Name DecodeName(std::uint64_t raw) {
  const auto bits = [raw](unsigned lsb, unsigned width) {
    return (raw >> lsb) & ((std::uint64_t{1} << width) - 1);
  };
  Name n;
  n.identity_number = static_cast<std::uint32_t>(bits(0, 21));
  n.manufacturer_code = static_cast<std::uint16_t>(bits(21, 11));
  n.ecu_instance = static_cast<std::uint8_t>(bits(32, 3));
  n.function_instance = static_cast<std::uint8_t>(bits(35, 5));
  n.function = static_cast<std::uint8_t>(bits(40, 8));
  n.reserved = bits(48, 1) != 0;
  n.device_class = static_cast<std::uint8_t>(bits(49, 7));
  n.device_class_instance = static_cast<std::uint8_t>(bits(56, 4));
  n.industry_group = static_cast<std::uint8_t>(bits(60, 3));
  n.self_configurable_address = bits(63, 1) != 0;
  return n;
}

bool NameWins(const Name& a, const Name& b) { return EncodeName(a) < EncodeName(b); }

Frame Encode(const AddressClaimed& msg, std::uint8_t source, std::uint8_t destination,
             std::uint8_t priority) {
  Frame f = MakeExtended(priority, kAddressClaimedPgn, source, destination, 8);
  const std::uint64_t raw = EncodeName(msg.name);
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(raw >> (8 * i));
  return f;
}

DecodeResult<AddressClaimed> DecodeAddressClaimed(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kAddressClaimedPgn, 8)) {
    return Reject<AddressClaimed>(why);
  }
  std::uint64_t raw = 0;
  for (int i = 0; i < 8; ++i) raw |= std::uint64_t{frame.data[i]} << (8 * i);
  return Accept(AddressClaimed{DecodeName(raw)});
}

Frame Encode(const Request& msg, std::uint8_t source, std::uint8_t destination,
             std::uint8_t priority) {
  EHSTEER_CHECK(msg.requested_pgn <= kPgnMask);
  Frame f = MakeExtended(priority, kRequestPgn, source, destination, kRequestDlc);
  for (int i = 0; i < 3; ++i) f.data[i] = static_cast<std::uint8_t>(msg.requested_pgn >> (8 * i));
  return f;
}

DecodeResult<Request> DecodeRequest(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kRequestPgn, kRequestDlc)) {
    return Reject<Request>(why);
  }
  const std::uint32_t pgn = frame.data[0] | frame.data[1] << 8 | std::uint32_t{frame.data[2]} << 16;
  if (pgn > kPgnMask) return Reject<Request>("requested PGN wider than 18 bits");
  return Accept(Request{pgn});
}

}  // namespace ehsteer::can
