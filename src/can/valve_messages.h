// ISO 11783-7 auxiliary valve: Auxiliary Valve Command (PGN 65072 + n), the signed
// set-point of the PVED-CC style interface, Auxiliary Valve Estimated Flow (PGN 65040 + n).
// Contract (units, signs, clamping, "not available" codes, rejections): can/messages.h.
#pragma once

#include <cstdint>
#include <optional>

#include "can/frame.h"
#include "can/j1939.h"
#include "can/message_types.h"
#include "common/time.h"

namespace ehsteer::can {

// 9. Auxiliary Valve Command, ISO 11783-7 PGN 65072 + valve number (0..15), PDU2, priority 3,
// every 100 ms while active and at least 10 ms apart. The actuator answers with Auxiliary
// Valve Estimated Flow, PGN 65040 + valve number, every 100 ms, from SA 0x80 + valve number,
// and blocks on its own after 300 ms without a command.
inline constexpr std::uint32_t kAuxValveCommandPgnBase = 65072;        ///< 0xFE30
inline constexpr std::uint32_t kAuxValveEstimatedFlowPgnBase = 65040;  ///< 0xFE10
inline constexpr std::uint8_t kMaxValveNumber = 15;
inline constexpr std::uint8_t kValveActuatorBaseAddress = 0x80;
inline constexpr std::uint8_t kAuxValveCommandPriority = 3;
/// Project choice: the database gives no priority for Estimated Flow; same as the command.
inline constexpr std::uint8_t kAuxValveEstimatedFlowPriority = 3;
inline constexpr TimeNs kAuxValveCommandPeriodNs = 100 * kNsPerMs;
inline constexpr TimeNs kAuxValveCommandMinGapNs = 10 * kNsPerMs;
inline constexpr TimeNs kAuxValveEstimatedFlowPeriodNs = 100 * kNsPerMs;
inline constexpr TimeNs kAuxValveCommandTimeoutNs = 300 * kNsPerMs;  ///< actuator default
inline constexpr std::uint8_t kAuxValveCommandMinDlc = 5;
inline constexpr std::uint8_t kAuxValveEstimatedFlowMinDlc = 4;
inline constexpr double kPortFlowResolutionPct = 0.4;                ///< ISO 11783-7
inline constexpr std::uint8_t kPortFlowRawMax = 250;                 ///< = 100 %
inline constexpr double kExtendedPortFlowResolutionPct = 0.0015625;  ///< ISO 11783-7
inline constexpr std::uint16_t kExtendedPortFlowRawMax = 64000;      ///< = 100 %
inline constexpr double kEstimatedFlowResolutionPct = 1.0;           ///< ISO 11783-7
inline constexpr double kEstimatedFlowOffsetPct = -125.0;

enum class ValveState : std::uint8_t {
  kBlock = 0,
  kExtend = 1,
  kRetract = 2,
  kFloat = 3,
  kDontCare = 15
};

/// Byte 3 bits 7-8; 10 and 11 pass through as raw values.
enum class FailSafeMode : std::uint8_t { kBlock = 0, kFloat = 1 };

struct AuxValveCommand {
  std::uint8_t valve_number = 0;     ///< 0..15, selects the PGN; a wider number is a bug (CHECK)
  double port_flow_pct = 0.0;        ///< 0..100 %, 0.4 %/bit; NaN is sent as 0 %
  std::uint8_t resolution_mode = 0;  ///< byte 2 bits 1-2; 0 = standard resolution only
  ValveState state = ValveState::kBlock;
  FailSafeMode fail_safe_mode = FailSafeMode::kBlock;
  std::optional<double> extended_port_flow_pct;  ///< empty = 0xFFFF "not used"

  friend bool operator==(const AuxValveCommand&, const AuxValveCommand&) = default;
};
Frame Encode(const AuxValveCommand& msg, std::uint8_t source,
             std::uint8_t priority = kAuxValveCommandPriority);
/// Also rejects a port flow byte above 250 and an extended port flow from 64001 to 0xFAFF
/// (above 100 %; 0xFB00 and above decode as "not used"): the valve must not guess a flow.
DecodeResult<AuxValveCommand> DecodeAuxValveCommand(const Frame& frame);

/// Signed set-point of the PVED-CC style interface: -250..250 counts of 0.4 %.
/// Positive = extend port, negative = retract port, 0 = block with 0 % flow. Which steering
/// direction "extend" is depends on the cylinder plumbing and is the ECU's parameter, not ours.
inline constexpr int kValveSetPointMax = 250;
/// Clamps |set_point| to 250 and fills state and port_flow_pct of a command for `valve_number`.
AuxValveCommand AuxValveCommandFromSetPoint(int set_point, std::uint8_t valve_number = 0,
                                            FailSafeMode fail_safe = FailSafeMode::kBlock);
/// Inverse: +counts for extend, -counts for retract, 0 for block, float and don't care.
int SetPointOf(const AuxValveCommand& command);

struct AuxValveEstimatedFlow {
  std::uint8_t valve_number = 0;           ///< 0..15
  std::optional<double> extend_flow_pct;   ///< -125..125 %, 1 %/bit; raw > 250 = empty
  std::optional<double> retract_flow_pct;  ///< same scaling
  ValveState state = ValveState::kBlock;
  FailSafeMode fail_safe_mode = FailSafeMode::kBlock;
  /// Byte 4: the exact limit/spool bit layout is unverified, so it passes through raw.
  std::uint8_t limit_status_raw = 0xFF;

  friend bool operator==(const AuxValveEstimatedFlow&, const AuxValveEstimatedFlow&) = default;
};
Frame Encode(const AuxValveEstimatedFlow& msg, std::uint8_t source,
             std::uint8_t priority = kAuxValveEstimatedFlowPriority);
DecodeResult<AuxValveEstimatedFlow> DecodeAuxValveEstimatedFlow(const Frame& frame);

}  // namespace ehsteer::can
