// ISO 11783-7 guidance: Guidance System Command (PGN 44288) and Guidance Machine Status
// (PGN 44032).
// Contract (units, signs, clamping, "not available" codes, rejections): can/messages.h.
#pragma once

#include <cstdint>
#include <optional>

#include "can/frame.h"
#include "can/j1939.h"
#include "can/message_types.h"
#include "common/time.h"

namespace ehsteer::can {

// 7. Guidance System Command, ISO 11783-7 PGN 44288 (0xAD00), PDU1 to the steering ECU,
// priority 3, every 100 ms, stale after 150 ms. Wire curvature is positive = turn RIGHT,
// internal curvature is positive = LEFT, so the codec negates it.
inline constexpr std::uint32_t kGuidanceSystemCommandPgn = 44288;
inline constexpr std::uint8_t kGuidanceSystemCommandPriority = 3;
inline constexpr TimeNs kGuidanceSystemCommandPeriodNs = 100 * kNsPerMs;
inline constexpr TimeNs kGuidanceSystemCommandTimeoutNs = 150 * kNsPerMs;
/// The thesis's VT sends only bytes 1-3 (id 0x0CAD1938), which carry every defined field.
inline constexpr std::uint8_t kGuidanceSystemCommandMinDlc = 3;
inline constexpr double kCurvatureResolutionPerKm = 0.25;  ///< ISO 11783-7
inline constexpr double kCurvatureOffsetPerKm = -8032.0;   ///< raw 32128 = straight
inline constexpr std::uint16_t kCurvatureRawMax = 0xFAFF;  ///< +8031.75 km^-1 on the wire

enum class CurvatureCommandStatus : std::uint8_t {
  kNotIntendedForSteering = 0,
  kIntendedForSteering = 1,
  kError = 2,
  kNotAvailable = 3
};

struct GuidanceSystemCommand {
  /// Path curvature, positive LEFT, 1/km; encodable [-8031.75, +8032] (the wire range negated).
  std::optional<double> curvature_per_km;
  CurvatureCommandStatus status = CurvatureCommandStatus::kNotIntendedForSteering;

  friend bool operator==(const GuidanceSystemCommand&, const GuidanceSystemCommand&) = default;
};
Frame Encode(const GuidanceSystemCommand& msg, std::uint8_t source, std::uint8_t destination,
             std::uint8_t priority = kGuidanceSystemCommandPriority);
DecodeResult<GuidanceSystemCommand> DecodeGuidanceSystemCommand(const Frame& frame);

// ---------------------------------------------------------------------------------------------
// 8. Guidance Machine Status, ISO 11783-7 PGN 44032 (0xAC00), PDU1 from the steering ECU,
// priority 3, every 100 ms. Curvature as in 7 (internal positive left).
inline constexpr std::uint32_t kGuidanceMachineStatusPgn = 44032;
inline constexpr std::uint8_t kGuidanceMachineStatusPriority = 3;
inline constexpr TimeNs kGuidanceMachineStatusPeriodNs = 100 * kNsPerMs;
inline constexpr std::uint8_t kGuidanceMachineStatusMinDlc = 5;

/// Byte 4 bits 6-8. "High"/"low" are kept as on the wire (they refer to the wire's
/// right-positive curvature); 4 and 5 are undefined and pass through as raw values.
enum class GuidanceLimitStatus : std::uint8_t {
  kNotLimited = 0,
  kOperatorLimited = 1,
  kLimitedHigh = 2,
  kLimitedLow = 3,
  kNonRecoverableFault = 6,
  kNotAvailable = 7
};

/// Byte 5 bits 1-6; only the codes the database names. Others pass through as raw values.
enum class GuidanceExitReason : std::uint8_t {
  kAllClear = 0,
  kRemoteCommandTimeout = 5,
  kOutOfRange = 6,
  kFunctionFault = 9,
  kNotAvailable = 63
};

struct GuidanceMachineStatus {
  std::optional<double> estimated_curvature_per_km;  ///< positive LEFT
  TwoBitStatus mechanical_system_lockout = TwoBitStatus::kNotAvailable;
  TwoBitStatus steering_system_readiness = TwoBitStatus::kNotAvailable;
  TwoBitStatus steering_input_position_status = TwoBitStatus::kNotAvailable;
  TwoBitStatus request_reset_command_status = TwoBitStatus::kNotAvailable;
  GuidanceLimitStatus guidance_limit_status = GuidanceLimitStatus::kNotAvailable;
  GuidanceExitReason exit_reason = GuidanceExitReason::kNotAvailable;  ///< 6 bits
  TwoBitStatus remote_engage_switch_status = TwoBitStatus::kNotAvailable;

  friend bool operator==(const GuidanceMachineStatus&, const GuidanceMachineStatus&) = default;
};
/// Bit fields wider than their slot (an exit reason > 63) are clamped to the field's all-ones.
Frame Encode(const GuidanceMachineStatus& msg, std::uint8_t source,
             std::uint8_t destination = kGlobalAddress,
             std::uint8_t priority = kGuidanceMachineStatusPriority);
DecodeResult<GuidanceMachineStatus> DecodeGuidanceMachineStatus(const Frame& frame);

}  // namespace ehsteer::can
