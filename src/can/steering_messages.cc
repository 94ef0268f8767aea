#include "can/steering_messages.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "can/message_codec.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::can {

using namespace codec;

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

}  // namespace ehsteer::can
