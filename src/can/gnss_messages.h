// NMEA 2000 GNSS/INS messages: GNSS Position Rapid Update (129025), Speed (128259),
// Vessel Heading (127250), Attitude (127257), and the yaw/heading conversion.
// Contract (units, signs, clamping, "not available" codes, rejections): can/messages.h.
#pragma once

#include <cstdint>
#include <optional>

#include "can/frame.h"
#include "can/j1939.h"
#include "can/message_types.h"
#include "common/time.h"

namespace ehsteer::can {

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
inline constexpr double kSpeedResolutionMPerS = 0.01;

struct Speed {
  std::uint8_t sid = 0xFF;                   ///< sequence id tying readings of one instant
  std::optional<double> water_speed_m_s;     ///< NA on a tractor; clamped to >= 0
  std::optional<double> ground_speed_m_s;    ///< speed over ground, magnitude; clamped >= 0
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

}  // namespace ehsteer::can
