// Pure encode/decode of every message of the steering network (shared/brief/CAN-DATABASE.md).
//
// Contract, the same for every message:
//  - Each message is a plain struct in the project's conventions: SI or unit-suffixed fields,
//    ISO 8855 signs (x forward, y left, z up; yaw and steered-wheel angle positive LEFT).
//    Conversion to the wire's sign and reference happens here and nowhere else.
//  - `Frame Encode(const X&, addressing...)` never throws and never allocates. A value outside
//    the field's range is clamped to the nearest valid raw value (never wrapped); scaling rounds
//    to nearest (half away from zero). A NaN in a field that has a "not available" code is sent
//    as that code; in a field without one it is sent as the neutral value documented at the
//    field. Reserved and unused bits are sent as 1; bytes past the DLC stay 0xFF.
//  - `DecodeResult<X> DecodeX(const Frame&)` rejects, with a static reason string, a frame with
//    the wrong identifier format (11 vs 29 bit), the wrong identifier/PGN, a DLC above 8 or a DLC
//    shorter than the last byte that carries a defined field. "Not available" fields decode to
//    an empty std::optional. The addressing of a J1939 frame (source, destination, priority) is
//    not part of the struct: read it from frame.id with the helpers of can/j1939.h.
//  - NMEA 2000 numeric fields: all-ones (unsigned) or 0x7FFF.. (signed) is "not available"; the
//    two codes just below it are kept free too (NMEA 2000 uses them for "out of range" and
//    "reserved"), so a clamped value never turns into a special code, and they decode as empty.
//    ISO 11783 two-byte fields are valid up to 0xFAFF (J1939 parameter ranges); above is empty.
// SPNs are not cited: the database gives none and we have not verified them; scalings marked
// "project-defined" are this project's own definition.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "can/frame.h"
#include "can/j1939.h"
#include "common/time.h"

namespace ehsteer::can {

/// Outcome of a decoder: `value` is meaningful only when `ok`; `reason` is a static string.
template <typename T>
struct DecodeResult {
  bool ok = false;
  T value{};
  const char* reason = "";

  explicit operator bool() const { return ok; }
};

/// The ubiquitous J1939 two-bit state: 00 no/off/not ready, 01 yes/on/ready, 10 error, 11 NA.
enum class TwoBitStatus : std::uint8_t { kNo = 0, kYes = 1, kError = 2, kNotAvailable = 3 };

// ---------------------------------------------------------------------------------------------
// 1. GNSS Position Rapid Update, NMEA 2000 PGN 129025, priority 2, every 100 ms.
inline constexpr std::uint32_t kGnssPositionPgn = 129025;
inline constexpr std::uint8_t kGnssPositionPriority = 2;
inline constexpr TimeNs kGnssPositionPeriodNs = 100 * kNsPerMs;
inline constexpr double kLatLonResolutionDeg = 1e-7;

struct GnssPositionRapidUpdate {
  std::optional<double> latitude_deg;   ///< WGS84, north positive; clamped to [-90, 90]
  std::optional<double> longitude_deg;  ///< WGS84, east positive; clamped to [-180, 180]

  friend bool operator==(const GnssPositionRapidUpdate&, const GnssPositionRapidUpdate&) = default;
};
Frame Encode(const GnssPositionRapidUpdate& msg, std::uint8_t source,
             std::uint8_t priority = kGnssPositionPriority);
DecodeResult<GnssPositionRapidUpdate> DecodeGnssPositionRapidUpdate(const Frame& frame);

// ---------------------------------------------------------------------------------------------
// 2. Speed, NMEA 2000 PGN 128259, priority 2 (no period in the database; sender's choice).
inline constexpr std::uint32_t kSpeedPgn = 128259;
inline constexpr std::uint8_t kSpeedPriority = 2;
inline constexpr double kSpeedResolutionMps = 0.01;

struct Speed {
  std::uint8_t sid = 0xFF;                   ///< sequence id tying readings of one instant
  std::optional<double> water_speed_mps;     ///< NA on a tractor; clamped to >= 0
  std::optional<double> ground_speed_mps;    ///< speed over ground, magnitude; clamped >= 0
  std::uint8_t water_reference_type = 0xFF;  ///< byte 6, raw (0xFF = NA)
  std::uint8_t speed_direction = 0x0F;       ///< byte 7 bits 1-4, raw (0xF = NA)

  friend bool operator==(const Speed&, const Speed&) = default;
};
Frame Encode(const Speed& msg, std::uint8_t source, std::uint8_t priority = kSpeedPriority);
DecodeResult<Speed> DecodeSpeed(const Frame& frame);

// ---------------------------------------------------------------------------------------------
// 3. Vessel Heading, NMEA 2000 PGN 127250, priority 2, every 100 ms.
// Wire: heading 0..2 pi clockwise from north. Internal: yaw in the local east-north-up frame,
// 0 = east, counterclockwise (left) positive, in (-pi, pi]: yaw = pi/2 - heading.
inline constexpr std::uint32_t kVesselHeadingPgn = 127250;
inline constexpr std::uint8_t kVesselHeadingPriority = 2;
inline constexpr TimeNs kVesselHeadingPeriodNs = 100 * kNsPerMs;
inline constexpr double kAngleResolutionRad = 1e-4;  ///< NMEA 2000 angles, 127250 and 127257

enum class HeadingReference : std::uint8_t {
  kTrue = 0,
  kMagnetic = 1,
  kError = 2,
  kNotAvailable = 3
};

struct VesselHeading {
  std::uint8_t sid = 0xFF;
  std::optional<double> yaw_rad;        ///< ENU yaw, see above
  std::optional<double> deviation_rad;  ///< magnetic deviation, positive counterclockwise (west);
                                        ///< the wire's sign (positive east) is flipped
  std::optional<double> variation_rad;  ///< magnetic variation, same sign rule as deviation
  HeadingReference reference = HeadingReference::kTrue;

  friend bool operator==(const VesselHeading&, const VesselHeading&) = default;
};
Frame Encode(const VesselHeading& msg, std::uint8_t source,
             std::uint8_t priority = kVesselHeadingPriority);
DecodeResult<VesselHeading> DecodeVesselHeading(const Frame& frame);

/// ENU yaw (0 = east, CCW positive) in (-pi, pi] from a compass heading (CW from north).
double YawFromHeading(double heading_rad);
/// Compass heading (CW from north) in [0, 2 pi) from an ENU yaw.
double HeadingFromYaw(double yaw_rad);

// ---------------------------------------------------------------------------------------------
// 4. Attitude, NMEA 2000 PGN 127257, priority 3 (no period in the database).
// The database gives only units; the wire is taken to use the marine/aviation (NED) signs:
// yaw clockwise from north, pitch positive bow up, roll positive starboard down. Internal is
// ISO 8855: yaw as VesselHeading (ENU), pitch positive nose DOWN, roll positive right side down.
inline constexpr std::uint32_t kAttitudePgn = 127257;
inline constexpr std::uint8_t kAttitudePriority = 3;

struct Attitude {
  std::uint8_t sid = 0xFF;
  std::optional<double> yaw_rad;    ///< ENU yaw in (-pi, pi]
  std::optional<double> pitch_rad;  ///< ISO 8855: positive nose down (wire: bow up, flipped)
  std::optional<double> roll_rad;   ///< ISO 8855: positive right side down (wire: same sign)

  friend bool operator==(const Attitude&, const Attitude&) = default;
};
Frame Encode(const Attitude& msg, std::uint8_t source, std::uint8_t priority = kAttitudePriority);
DecodeResult<Attitude> DecodeAttitude(const Frame& frame);

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
// 10. Network management, ISO 11783-5. Address Claimed PGN 60928 (PF 0xEE, priority 6, DLC 8)
// carries the 64-bit NAME; a node that cannot claim sends it from kNullAddress. Request PGN
// 59904 (PF 0xEA, DLC 3) carries the requested PGN, LSB first.
inline constexpr std::uint32_t kAddressClaimedPgn = 60928;
inline constexpr std::uint8_t kAddressClaimedPriority = 6;
inline constexpr std::uint32_t kRequestPgn = 59904;
/// J1939-21 default for requests; the database gives none.
inline constexpr std::uint8_t kRequestPriority = 6;
inline constexpr std::uint8_t kRequestDlc = 3;
inline constexpr std::uint8_t kIndustryGroupAgricultural = 2;

/// The manufacturer code in every NAME of ours. 2045-2047 are the top of the 11-bit field,
/// which NMEA 2000 tools read as "reserved / error / not available" (no manufacturer); 2044 is
/// the highest value they show as a code. It is not assigned to any manufacturer in the public
/// lists we know of: a product must use the code SAE / NMEA assigned to its maker.
inline constexpr std::uint16_t kEhsteerManufacturerCode = 2044;

/// The NAME, field widths in bits in the comments. A lower encoded NAME wins a contention.
struct Name {
  std::uint32_t identity_number = 0;    ///< 21, bits 0-20
  std::uint16_t manufacturer_code = 0;  ///< 11, bits 21-31
  std::uint8_t ecu_instance = 0;        ///< 3, bits 32-34
  std::uint8_t function_instance = 0;   ///< 5, bits 35-39
  std::uint8_t function = 0;            ///< 8, bits 40-47
  /// Bit 48, reserved: ISO 11783-5 / J1939-81 send it as 0 (ValidateName refuses 1 in a NAME
  /// we configure); decoded as found so that a foreign NAME round-trips unchanged.
  bool reserved = false;
  std::uint8_t device_class = 0;                             ///< 7, bits 49-55
  std::uint8_t device_class_instance = 0;                    ///< 4, bits 56-59
  std::uint8_t industry_group = kIndustryGroupAgricultural;  ///< 3, bits 60-62
  bool self_configurable_address = false;                    ///< bit 63

  friend bool operator==(const Name&, const Name&) = default;
};

/// Throws ConfigError naming the first field that does not fit its width, or a set reserved
/// bit 48. Call it once when a node is configured; EncodeName then only CHECKs the widths.
void ValidateName(const Name& name);
std::uint64_t EncodeName(const Name& name);
Name DecodeName(std::uint64_t raw);
/// True when `a` wins an address contention against `b` (numerically lower NAME).
bool NameWins(const Name& a, const Name& b);

struct AddressClaimed {
  Name name;

  friend bool operator==(const AddressClaimed&, const AddressClaimed&) = default;
};
Frame Encode(const AddressClaimed& msg, std::uint8_t source,
             std::uint8_t destination = kGlobalAddress,
             std::uint8_t priority = kAddressClaimedPriority);
DecodeResult<AddressClaimed> DecodeAddressClaimed(const Frame& frame);

struct Request {
  std::uint32_t requested_pgn = kAddressClaimedPgn;  ///< 18 bits; wider is a bug (CHECK)

  friend bool operator==(const Request&, const Request&) = default;
};
Frame Encode(const Request& msg, std::uint8_t source, std::uint8_t destination = kGlobalAddress,
             std::uint8_t priority = kRequestPriority);
/// Also rejects a requested PGN wider than 18 bits.
DecodeResult<Request> DecodeRequest(const Frame& frame);

// ---------------------------------------------------------------------------------------------
/// One row per message of the database: name, identifier, priority, length and the period the
/// database (or the standard) recommends. `id_or_pgn` is the 11-bit identifier for standard
/// frames, the PGN (valve 0 for the valve PGNs) otherwise. database_period_ns = 0: on event or
/// the database gives none; priority is unused for 11-bit frames. The period each message is
/// actually sent at on our network, and by whom, is ecu::kNetworkSchedule, which refers to these
/// rows instead of restating them.
struct MessageSpec {
  const char* name;
  std::uint32_t id_or_pgn;
  bool extended;
  std::uint8_t priority;
  TimeNs database_period_ns;
  std::uint8_t dlc;
};

inline constexpr std::array<MessageSpec, 12> kMessageSpecs{{
    {"GNSS Position Rapid Update", kGnssPositionPgn, true, kGnssPositionPriority,
     kGnssPositionPeriodNs, 8},
    {"Speed", kSpeedPgn, true, kSpeedPriority, 0, 8},
    {"Vessel Heading", kVesselHeadingPgn, true, kVesselHeadingPriority, kVesselHeadingPeriodNs, 8},
    {"Attitude", kAttitudePgn, true, kAttitudePriority, 0, 8},
    {"Target Angle", kTargetAngleId, false, 0, 0, kTargetAngleDlc},
    {"Primary Steered Wheel Angle", kSteeredWheelAngleId, false, 0, 0, kSteeredWheelAngleDlc},
    {"Guidance System Command", kGuidanceSystemCommandPgn, true, kGuidanceSystemCommandPriority,
     kGuidanceSystemCommandPeriodNs, 8},
    {"Guidance Machine Status", kGuidanceMachineStatusPgn, true, kGuidanceMachineStatusPriority,
     kGuidanceMachineStatusPeriodNs, 8},
    {"Auxiliary Valve Command", kAuxValveCommandPgnBase, true, kAuxValveCommandPriority,
     kAuxValveCommandPeriodNs, 8},
    {"Auxiliary Valve Estimated Flow", kAuxValveEstimatedFlowPgnBase, true,
     kAuxValveEstimatedFlowPriority, kAuxValveEstimatedFlowPeriodNs, 8},
    {"Address Claimed", kAddressClaimedPgn, true, kAddressClaimedPriority, 0, 8},
    {"Request", kRequestPgn, true, kRequestPriority, 0, kRequestDlc},
}};

/// The row of kMessageSpecs for an identifier (standard) or PGN (extended); nullptr if none.
constexpr const MessageSpec* FindMessageSpec(std::uint32_t id_or_pgn, bool extended) {
  for (const MessageSpec& spec : kMessageSpecs) {
    if (spec.id_or_pgn == id_or_pgn && spec.extended == extended) return &spec;
  }
  return nullptr;
}

}  // namespace ehsteer::can
