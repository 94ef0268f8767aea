// Pure encode/decode of every message of the steering network (docs/can-database.md):
// the umbrella header of the message families, one header each (gnss_messages.h,
// steering_messages.h, guidance_messages.h, valve_messages.h, network_messages.h; what they
// share: message_types.h), and the table of every message, kMessageSpecs.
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

#include "can/frame.h"
#include "can/gnss_messages.h"
#include "can/guidance_messages.h"
#include "can/j1939.h"
#include "can/message_types.h"
#include "can/network_messages.h"
#include "can/steering_messages.h"
#include "can/valve_messages.h"
#include "common/time.h"

namespace ehsteer::can {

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
