// The steering messages of the thesis rig, proprietary 11-bit: Target Angle (0x600) and
// Primary Steered Wheel Angle (0x105).
// Contract (units, signs, clamping, "not available" codes, rejections): can/messages.h.
#pragma once

#include <cstdint>
#include <optional>

#include "can/frame.h"
#include "can/j1939.h"
#include "can/message_types.h"
#include "common/time.h"

namespace ehsteer::can {

// 5. Target Angle, proprietary 11-bit id 0x600, DLC 3 (no period in the database).
inline constexpr std::uint32_t kTargetAngleId = 0x600;
inline constexpr std::uint8_t kTargetAngleDlc = 3;
inline constexpr double kTargetAngleResolutionDeg = 0.01;  ///< project-defined
inline constexpr std::uint8_t kTargetAngleModeOff = 0x00;
inline constexpr std::uint8_t kTargetAngleModeOn = 0x01;

struct TargetAngle {
  bool auto_steer_on = false;
  /// Steered-wheel angle, positive left; int16 range +-327.68 deg, no NA code. A NaN is
  /// encoded as auto-steer OFF with 0 deg, because the only safe reading of "no target" is
  /// "do not steer".
  double target_angle_deg = 0.0;

  friend bool operator==(const TargetAngle&, const TargetAngle&) = default;
};
Frame Encode(const TargetAngle& msg);
/// Also rejects a mode byte other than 0x00/0x01: engaging must never be a guess.
DecodeResult<TargetAngle> DecodeTargetAngle(const Frame& frame);

// ---------------------------------------------------------------------------------------------
// 6. Primary Steered Wheel Angle, proprietary 11-bit id 0x105, DLC 2 (no period in database).
inline constexpr std::uint32_t kSteeredWheelAngleId = 0x105;
inline constexpr std::uint8_t kSteeredWheelAngleDlc = 2;
inline constexpr double kWheelAngleResolutionDeg = 0.01;          ///< project-defined
inline constexpr double kWheelAngleOffsetDeg = -327.68;           ///< raw 0x8000 = straight
inline constexpr std::uint16_t kWheelAngleNotAvailable = 0xFFFF;  ///< all-ones rule

struct SteeredWheelAngle {
  /// Positive left; encodable range [-327.68, +327.66] deg (0xFFFF is "not available").
  std::optional<double> wheel_angle_deg;

  friend bool operator==(const SteeredWheelAngle&, const SteeredWheelAngle&) = default;
};
Frame Encode(const SteeredWheelAngle& msg);
DecodeResult<SteeredWheelAngle> DecodeSteeredWheelAngle(const Frame& frame);

}  // namespace ehsteer::can
