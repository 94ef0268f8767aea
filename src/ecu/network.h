// The timing of the whole steering network in one place (STYLE.md 10; docs/system.md 7;
// docs/can-database.md). Every node takes its message periods from this table; each row points at
// its message's database row (can::kMessageSpecs) for name, identifier and priority.
//
// Channel 1: 500 kbit/s (EPS, path tracker / target source, VT, GNSS/INS, steering ECU).
// Channel 2: 250 kbit/s (EHPV PVED-CC, wheel-angle sensor, steering ECU).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "can/messages.h"
#include "common/time.h"

namespace ehsteer::ecu {

inline constexpr int kChannel1BitRate = 500'000;
inline constexpr int kChannel2BitRate = 250'000;

inline constexpr std::uint8_t kSteeringEcuAddress = 0x19;
inline constexpr std::uint8_t kEhpvAddress = 0x80;
inline constexpr std::uint8_t kEpsAddress = 0x13;
inline constexpr std::uint8_t kPathTrackerAddress = 0x1C;
inline constexpr std::uint8_t kGnssAddress = 0x1D;
inline constexpr std::uint8_t kVtAddress = 0x38;

enum class MessageId {
  kTargetAngle,
  kSteeredWheelAngle,
  kAuxValveCommand,
  kAuxValveEstimatedFlow,
  kGuidanceSystemCommand,
  kGuidanceMachineStatus,
  kAddressClaimed,
  kGnssPosition,
  kVesselHeading,
  kSpeed,
  kAttitude,
};

/// Who sends a database message on our network, on which channel and how often. The message's
/// name, identifier, priority and length are its row of the database (can::kMessageSpecs),
/// referred to, not restated; where the period differs from the database's recommendation the
/// row says why.
struct MessageSchedule {
  MessageId id;
  const can::MessageSpec* spec;
  std::string_view sender;
  int channel;          ///< 1 or 2; 0: every channel
  TimeNs period_ns;     ///< as sent here; 0: on event
  std::string_view why_period;  ///< reason, where period_ns differs from the database's

  constexpr std::string_view name() const { return spec->name; }
  /// J1939 priority (11-bit proprietary frames: not applicable, 0).
  constexpr std::uint8_t priority() const { return spec->priority; }
};

namespace detail {
// By index, not by pointer comparison: a sanitizer build does not fold pointer comparisons into
// constants.
constexpr std::size_t SpecIndex(std::uint32_t id_or_pgn, bool extended) {
  for (std::size_t i = 0; i < can::kMessageSpecs.size(); ++i) {
    if (can::kMessageSpecs[i].id_or_pgn == id_or_pgn && can::kMessageSpecs[i].extended == extended) return i;
  }
  throw "network schedule row without a database row";  // compile-time only
}
constexpr const can::MessageSpec* Spec(std::uint32_t id_or_pgn, bool extended) {
  return &can::kMessageSpecs[SpecIndex(id_or_pgn, extended)];
}
// The control loop runs at 100 Hz, so the messages that close it run every 10 ms.
inline constexpr std::string_view kControlLoopPeriod =
    "the 100 Hz control loop: the ISO 11783-7 nominal 100 ms would add up to 100 ms of dead time; "
    "10 ms is the Auxiliary Valve Command's recommended minimum gap (docs/can-database.md 9)";
inline constexpr std::string_view kWithThePosition =
    "no period in the database: one set per GNSS/INS publication, with position and heading";
}  // namespace detail

inline constexpr std::array kNetworkSchedule = {
    MessageSchedule{MessageId::kTargetAngle, detail::Spec(can::kTargetAngleId, false), "target source", 1,
                    10 * kNsPerMs, detail::kControlLoopPeriod},
    MessageSchedule{MessageId::kSteeredWheelAngle, detail::Spec(can::kSteeredWheelAngleId, false),
                    "wheel-angle sensor", 2, 10 * kNsPerMs, detail::kControlLoopPeriod},
    MessageSchedule{MessageId::kAuxValveCommand, detail::Spec(can::kAuxValveCommandPgnBase, true), "steering ECU",
                    2, 10 * kNsPerMs, detail::kControlLoopPeriod},
    MessageSchedule{MessageId::kAuxValveEstimatedFlow, detail::Spec(can::kAuxValveEstimatedFlowPgnBase, true),
                    "EHPV", 2, can::kAuxValveEstimatedFlowPeriodNs, ""},
    MessageSchedule{MessageId::kGuidanceSystemCommand, detail::Spec(can::kGuidanceSystemCommandPgn, true),
                    "path tracker / VT", 1, can::kGuidanceSystemCommandPeriodNs, ""},
    MessageSchedule{MessageId::kGuidanceMachineStatus, detail::Spec(can::kGuidanceMachineStatusPgn, true),
                    "steering ECU", 1, can::kGuidanceMachineStatusPeriodNs, ""},
    MessageSchedule{MessageId::kAddressClaimed, detail::Spec(can::kAddressClaimedPgn, true),
                    "every ISOBUS node (on start / request)", 0, 0, ""},
    MessageSchedule{MessageId::kGnssPosition, detail::Spec(can::kGnssPositionPgn, true), "GNSS/INS", 1,
                    can::kGnssPositionPeriodNs, ""},
    MessageSchedule{MessageId::kVesselHeading, detail::Spec(can::kVesselHeadingPgn, true), "GNSS/INS", 1,
                    can::kVesselHeadingPeriodNs, ""},
    MessageSchedule{MessageId::kSpeed, detail::Spec(can::kSpeedPgn, true), "GNSS/INS", 1, 100 * kNsPerMs,
                    detail::kWithThePosition},
    MessageSchedule{MessageId::kAttitude, detail::Spec(can::kAttitudePgn, true), "GNSS/INS", 1, 100 * kNsPerMs,
                    detail::kWithThePosition},
};

constexpr const MessageSchedule& Schedule(MessageId id) {
  for (const auto& m : kNetworkSchedule) {
    if (m.id == id) return m;
  }
  return kNetworkSchedule[0];  // unreachable for a listed id (checked by a test)
}

}  // namespace ehsteer::ecu
