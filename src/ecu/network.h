// The timing of the whole steering network in one place (STYLE.md 10; SYSTEM.md 7;
// CAN-DATABASE.md). Every node takes its message periods and priorities from this table.
//
// Channel 1: 500 kbit/s (EPS, path tracker / target source, VT, GNSS/INS, steering ECU).
// Channel 2: 250 kbit/s (EHPV PVED-CC, wheel-angle sensor, steering ECU).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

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

struct MessageSchedule {
  MessageId id;
  std::string_view name;
  std::string_view sender;
  int channel;
  std::uint8_t priority;  ///< J1939 priority (11-bit proprietary frames: not applicable, 0)
  TimeNs period_ns;
};

// Periods: the control loop runs at 100 Hz, so the messages that close it (target, wheel angle,
// valve command) run at 10 ms - the Auxiliary Valve Command's minimum gap (CAN-DATABASE.md 9);
// the ISO 11783-7 100 ms nominal would add up to 100 ms of dead time.
inline constexpr std::array kNetworkSchedule = {
    MessageSchedule{MessageId::kTargetAngle, "Target Angle 0x600", "target source", 1, 0,
                    10 * kNsPerMs},
    MessageSchedule{MessageId::kSteeredWheelAngle, "Primary Steered Wheel Angle 0x105",
                    "wheel-angle sensor", 2, 0, 10 * kNsPerMs},
    MessageSchedule{MessageId::kAuxValveCommand, "Auxiliary Valve Command 65072", "steering ECU",
                    2, 3, 10 * kNsPerMs},
    MessageSchedule{MessageId::kAuxValveEstimatedFlow, "Auxiliary Valve Estimated Flow 65040",
                    "EHPV", 2, 3, 100 * kNsPerMs},
    MessageSchedule{MessageId::kGuidanceSystemCommand, "Guidance System Command 44288",
                    "path tracker / VT", 1, 3, 100 * kNsPerMs},
    MessageSchedule{MessageId::kGuidanceMachineStatus, "Guidance Machine Status 44032",
                    "steering ECU", 1, 3, 100 * kNsPerMs},
    MessageSchedule{MessageId::kAddressClaimed, "Address Claimed 60928 (on start / request)",
                    "every ISOBUS node", 0, 6, 0},
    // The GNSS/INS receiver (NMEA 2000): the database's 100 ms for position and heading; speed
    // and attitude (no period in the database) go with them, one set per publication.
    MessageSchedule{MessageId::kGnssPosition, "GNSS Position Rapid Update 129025", "GNSS/INS", 1, 2,
                    100 * kNsPerMs},
    MessageSchedule{MessageId::kVesselHeading, "Vessel Heading 127250", "GNSS/INS", 1, 2,
                    100 * kNsPerMs},
    MessageSchedule{MessageId::kSpeed, "Speed 128259", "GNSS/INS", 1, 2, 100 * kNsPerMs},
    MessageSchedule{MessageId::kAttitude, "Attitude 127257", "GNSS/INS", 1, 3, 100 * kNsPerMs},
};

constexpr const MessageSchedule& Schedule(MessageId id) {
  for (const auto& m : kNetworkSchedule) {
    if (m.id == id) return m;
  }
  return kNetworkSchedule[0];  // unreachable for a listed id (checked by a test)
}

}  // namespace ehsteer::ecu
