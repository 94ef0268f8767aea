#include "can/guidance_messages.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "can/message_codec.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::can {

using namespace codec;

namespace {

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

}  // namespace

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

}  // namespace ehsteer::can
