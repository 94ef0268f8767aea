// The operator's virtual terminal as a node on the steering network (docs/system.md 8; docs/vt.md).
// Pure logic over CAN frames, like the ECU nodes: no clock, no I/O, no allocation in Tick.
//   rx ch1: Speed 128259, Vessel Heading 127250, GNSS Position Rapid Update 129025 (GNSS/INS),
//           Target Angle 0x600 (path tracker), Guidance System Command 44288 from other sources
//           (a tracker driving a steer-ready ECU: curvature -> angle, delta = atan(L kappa)),
//           Guidance Machine Status 44032 (steering ECU), Address Claimed 60928, Request 59904
//   rx ch2 (optional, listen only): Primary Steered Wheel Angle 0x105, Auxiliary Valve Command
//           65072 + valve (the ECU's valve set-point). Without channel 2 the steered angle is
//           taken from 44032's estimated curvature (angle = atan(L kappa)) and marked so.
//   tx ch1: the thesis's auto-steer switch, 3 bytes, id 0x0CAD1938 (PGN 44288, priority 3, to
//           the steering ECU 0x19, from 0x38): 00 00 01 on, 00 00 00 off. Sent at once when the
//           operator changes it and repeated every switch_period (100 ms) in both states, so an
//           ECU that times the switch out (or restarts) always hears the operator's current
//           choice. Nothing is sent before the address claim (0x38, ISO 11783-5) is through.
// Derived view (VtView): engaged / standby / fault with the reason in words, from 44032's
// readiness, guidance limit status and exit code, the switch and the tracker's request;
// cross-track error of the rear-axle centre when a path is known; bus load per channel as seen
// by this node (received + sent frame bits over a 1 s window); a 30 s strip chart (target and
// steered angle, every 100 ms) and the driven track (a point every track_spacing) in fixed rings.
// Safety: the VT never switches auto-steer on by itself. It refuses "on" while it cannot
// engage (ECU silent, not ready, in fault, or the VT without an address); it switches itself
// off when the steering ECU goes silent (a restarted ECU must not engage without the operator)
// and when no operator display has been connected for display_timeout while on.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "can/address_claim.h"
#include "can/can_port.h"
#include "can/messages.h"
#include "common/time.h"
#include "ecu/network.h"
#include "guidance/path.h"
#include "vehicle/geodetic.h"

namespace ehsteer::vt {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct VtNodeConfig {
  std::uint8_t address = ecu::kVtAddress;
  std::uint8_t ecu_address = ecu::kSteeringEcuAddress;
  /// ISO 11783-5 NAME: function 29 (virtual terminal), identity 0x38 and manufacturer 0x7FB are
  /// project values; not self-configurable (the thesis's network uses fixed addresses).
  can::Name name{.identity_number = 0x38,
                 .manufacturer_code = 0x7FB,
                 .function = 29,
                 .device_class = 0,
                 .self_configurable_address = false};
  TimeNs switch_period_ns = ecu::Schedule(ecu::MessageId::kGuidanceSystemCommand).period_ns;
  /// No Guidance Machine Status for this long: the steering ECU is silent (3 periods).
  TimeNs ecu_silent_ns = 300 * kNsPerMs;
  /// A reading older than this is shown as stale.
  TimeNs stale_ns = 500 * kNsPerMs;
  /// Auto-steer on and no operator display connected for this long: the VT switches it off.
  TimeNs display_timeout_ns = 2 * kNsPerS;
  double wheelbase_m = 2.2;        ///< curvature <-> steered angle (the steering ECU's value)
  double antenna_forward_m = 1.0;  ///< GNSS antenna ahead of the rear-axle centre
  int channel1_bit_rate_bps = ecu::kChannel1BitRate;
  int channel2_bit_rate_bps = ecu::kChannel2BitRate;
  TimeNs load_window_ns = 1 * kNsPerS;
  TimeNs chart_period_ns = 100 * kNsPerMs;
  double track_spacing_m = 0.25;
  void Validate() const;
};

/// Overall auto-steer state as the operator sees it.
enum class EngageState { kEngaged, kStandby, kFault };
const char* ToString(EngageState s);
/// Guidance Machine Status fields in words (docs/can-database.md 8).
const char* DescribeReadiness(can::TwoBitStatus s);
const char* DescribeLimit(can::GuidanceLimitStatus s);
const char* DescribeExitReason(can::GuidanceExitReason r);

/// A value heard on the bus and when (time < 0: never).
struct Reading {
  double value = kNaN;
  TimeNs time_ns = -1;
  bool Heard() const { return time_ns >= 0; }
};

struct ChartSample {
  TimeNs t_ns = 0;
  double target_deg = kNaN;
  double steered_deg = kNaN;
};

struct TrackPoint {
  double east_m = 0.0;
  double north_m = 0.0;
};

struct VtView {
  TimeNs now_ns = 0;
  TimeNs stale_ns = 0;  ///< a Reading older than this is shown as stale (VtNodeConfig)
  // The node itself
  can::AddressClaimer::State claim = can::AddressClaimer::State::kIdle;
  std::uint8_t address = can::kNullAddress;
  bool switch_on = false;  ///< the operator's choice, as sent
  std::uint64_t switch_frames_sent = 0;
  std::uint64_t tx_failures = 0;
  bool display_connected = false;
  // GNSS/INS (ch1)
  Reading speed_m_s, heading_deg, latitude_deg, longitude_deg;
  Reading east_m, north_m;  ///< antenna in the local frame (the path's, or the first fix's)
  // Path tracker (ch1)
  Reading target_deg;
  bool target_requested = false;  ///< Target Angle mode on / 44288 intended for steering
  // Channel 2 (when listening) or 44032's curvature
  Reading steered_deg;
  bool steered_from_curvature = false;
  Reading setpoint;  ///< the ECU's signed valve set-point, -250..250 (+ extend, - retract)
  // Steering ECU (ch1)
  Reading machine_status;  ///< time of the last 44032 (value unused)
  can::GuidanceMachineStatus status;
  // Derived
  EngageState state = EngageState::kStandby;
  const char* reason = "";  ///< why the state is what it is, in words
  bool can_engage = false;
  const char* cannot_engage = "";  ///< why start is disabled ("" when it is not)
  const char* last_auto_off = "";  ///< why the VT last switched itself off ("" if never)
  bool path_known = false;
  Reading cross_track_m;  ///< signed, positive left of the path
  double path_s_m = kNaN;
  double bus_load_ch1_pct = kNaN;  ///< over the last complete window; NaN before one
  double bus_load_ch2_pct = kNaN;  ///< NaN when not listening on channel 2
  std::uint64_t frames_ch1 = 0;
  std::uint64_t frames_ch2 = 0;
  std::uint64_t malformed_frames = 0;
};

class VtNode {
 public:
  static constexpr std::size_t kChartCapacity = 512;   ///< > 30 s at 100 ms
  static constexpr std::size_t kTrackCapacity = 8192;  ///< 2 km at 0.25 m

  /// `channel2` may be null (not listening there). `path` (may be empty) and `frame` are
  /// copied; cross-track error needs both. Throws ConfigError for a bad configuration.
  VtNode(const VtNodeConfig& config, can::CanPort& channel1, can::CanPort* channel2,
         const guidance::Path& path = {}, std::optional<vehicle::LocalFrame> frame = {});
  /// Call every millisecond.
  void Tick(TimeNs now);
  /// The operator's start (true) / stop (false). Returns false, with *why, when "on" is refused
  /// (the switch stays off); "off" is always accepted. Sends at once when the address allows.
  bool RequestAutoSteer(bool on, TimeNs now, const char** why = nullptr);
  /// How many operator displays are connected (the HTTP server's event streams).
  void SetDisplays(int count, TimeNs now);

  const VtView& view() const { return view_; }
  const guidance::Path& path() const { return path_; }
  const VtNodeConfig& config() const { return config_; }
  /// Strip-chart samples, oldest first: i in [0, ChartSize()).
  std::size_t ChartSize() const { return chart_count_; }
  const ChartSample& ChartAt(std::size_t i) const;
  std::size_t TrackSize() const { return track_count_; }
  const TrackPoint& TrackAt(std::size_t i) const;

 private:
  void Drain();
  void OnChannel1(const can::Frame& f, TimeNs ts);
  void OnChannel2(const can::Frame& f, TimeNs ts);
  void OnPosition(double lat_deg, double lon_deg, TimeNs ts);
  void SendSwitch(TimeNs now);
  void Derive(TimeNs now);
  void SampleChart(TimeNs now);
  void UpdateLoad(TimeNs now);
  bool Fresh(const Reading& r, TimeNs now) const {
    return r.Heard() && now - r.time_ns <= config_.stale_ns;
  }

  VtNodeConfig config_;
  can::CanPort* ch1_;
  can::CanPort* ch2_;
  guidance::Path path_;
  std::optional<vehicle::LocalFrame> frame_;
  can::AddressClaimer claim_;
  bool started_ = false;
  bool switch_pending_ = false;
  TimeNs next_switch_ = 0;
  bool ecu_was_heard_ = false;
  TimeNs displays_gone_since_ = -1;
  int displays_ = 0;
  double hint_s_m_ = kNaN;
  // Bus load windows
  TimeNs window_start_ = -1;
  std::uint64_t bits_ch1_ = 0, bits_ch2_ = 0;
  // Rings
  std::array<ChartSample, kChartCapacity> chart_{};
  std::size_t chart_head_ = 0, chart_count_ = 0;
  TimeNs next_chart_ = 0;
  std::array<TrackPoint, kTrackCapacity> track_{};
  std::size_t track_head_ = 0, track_count_ = 0;
  VtView view_;
};

}  // namespace ehsteer::vt
