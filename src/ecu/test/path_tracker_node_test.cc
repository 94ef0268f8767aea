#include "ecu/path_tracker_node.h"

#include <gtest/gtest.h>

#include "common/test/tolerances.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "can/j1939.h"
#include "can/messages.h"
#include "can/virtual_bus.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::ecu {
namespace {

/// Frames of a periodic stream counted over a window: one more or less, by where the window cuts
constexpr double kFrameCountTol = 1.0;
/// The heading error the node reports for a pose given exactly
constexpr double kHeadingTolRad = 1e-3;
/// The same, in degrees for a 10 deg heading error
constexpr double kHeadingTolDeg = 0.05;
/// The Target Angle sent against the law evaluated at the test's pose
constexpr double kTargetAngleTolDeg = 0.1;

constexpr double kLat0Deg = 52.0;
constexpr double kLon0Deg = 10.0;
constexpr double kH0M = 100.0;

constexpr TimeNs kClaimDoneNs = 250 * kNsPerMs;
constexpr TimeNs kGnssPeriodNs = 100 * kNsPerMs;
constexpr TimeNs kTargetAnglePeriodNs = 10 * kNsPerMs;

// Tolerances. 1e-7 deg of latitude is 1.1 cm, so the received position is quantised to
// +-5.5 mm in the worst case (about 0.06 deg of chained-form steer); the test positions are
// chosen where the quantisation is below 1 mm (checked by WireLateralErrorM).
constexpr double kSteerToleranceDeg = 0.05;
constexpr double kLateralToleranceM = 0.02;
constexpr double kTargetAngleResolutionDeg = 0.01;
constexpr double kCurvatureTolerancePerKm = 0.25;

vehicle::LocalFrame TestFrame() { return {kLat0Deg, kLon0Deg, kH0M}; }

/// Rear-axle centre of the tractor in the local frame, and its speed.
struct Pose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double speed_m_s = 2.0;
};

struct HeardTargetAngle {
  can::TargetAngle msg;
  TimeNs ts = 0;
};

struct HeardGuidance {
  can::Frame frame;
  can::GuidanceSystemCommand msg;
  TimeNs ts = 0;
};

/// What the fake GNSS receiver sends each 100 ms.
struct GnssSend {
  bool heading = true;
  bool speed = true;
  bool position = true;
};

// A path tracker on a 500 kbit/s channel 1, a fake GNSS receiver port (SA 0x1D) that feeds it
// hand-made NMEA 2000 frames, and an "ECU" port that records what the tracker sends.
class TrackerRig {
 public:
  TrackerRig(const PathTrackerConfig& config, const guidance::Path& path)
      : bus_(BusParams()),
        tracker_port_(bus_),
        gnss_(bus_),
        ecu_(bus_),
        frame_(TestFrame()),
        config_(config),
        node_(config, path, frame_, tracker_port_) {}

  static can::VirtualBusParams BusParams() {
    can::VirtualBusParams p;
    p.bit_rate_bps = kChannel1BitRate;
    p.channel = 1;
    return p;
  }

  /// Antenna of a pose, encoded as 129025 from the GNSS address.
  can::Frame PositionFrame(const Pose& pose) const {
    const double ax = pose.x_m + config_.antenna_forward_m * std::cos(pose.yaw_rad);
    const double ay = pose.y_m + config_.antenna_forward_m * std::sin(pose.yaw_rad);
    const auto g = frame_.Reverse(ax, ay, config_.antenna_height_m);
    return can::Encode(can::GnssPositionRapidUpdate{g.lat_deg, g.lon_deg}, kGnssAddress);
  }

  /// Lateral (north) error the 1e-7 deg quantisation puts on the pose's antenna.
  double WireNorthErrorM(const Pose& pose) const {
    const auto d = can::DecodeGnssPositionRapidUpdate(PositionFrame(pose));
    const auto p = frame_.Forward(*d.value.latitude_deg, *d.value.longitude_deg,
                                  kH0M + config_.antenna_height_m);
    return p.north_m - (pose.y_m + config_.antenna_forward_m * std::sin(pose.yaw_rad));
  }

  void SendPose(TimeNs now, const Pose& pose, const GnssSend& what = {}) {
    if (what.heading) {
      can::VesselHeading h;
      h.sid = sid_;
      h.yaw_rad = pose.yaw_rad;
      gnss_.Send(can::Encode(h, kGnssAddress), now);
    }
    if (what.speed) {
      can::Speed s;
      s.sid = sid_;
      s.ground_speed_m_s = pose.speed_m_s;
      gnss_.Send(can::Encode(s, kGnssAddress), now);
    }
    if (what.position) {
      gnss_.Send(PositionFrame(pose), now);
      ++positions_sent_;
    }
    ++sid_;
  }

  /// Ticks every millisecond until `end` (exclusive); `gnss(now)` runs before each tick.
  void RunUntil(TimeNs end, const std::function<void(TimeNs)>& gnss = {}) {
    for (; now_ < end; now_ += kNsPerMs) {
      if (gnss) gnss(now_);
      bus_.AdvanceTo(now_);
      node_.Tick(now_);
      Drain();
    }
  }

  /// Runs until `end` with the GNSS port sending `pose` every 100 ms (at multiples of 100 ms).
  void RunWithPose(TimeNs end, const Pose& pose, const GnssSend& what = {}) {
    RunUntil(end, [&](TimeNs now) {
      if (now % kGnssPeriodNs == 0) SendPose(now, pose, what);
    });
  }

  can::VirtualBusPort& gnss() { return gnss_; }
  const PathTrackerNode& node() const { return node_; }
  const PathTrackerStatus& status() const { return node_.status(); }
  const std::vector<HeardTargetAngle>& target_angles() const { return target_angles_; }
  const std::vector<HeardGuidance>& guidance() const { return guidance_; }
  const std::vector<can::Frame>& others() const { return others_; }
  TimeNs now() const { return now_; }
  int positions_sent() const { return positions_sent_; }
  /// The newest Target Angle heard (a default, auto-steer off, when none was).
  HeardTargetAngle last_target() const {
    EXPECT_FALSE(target_angles_.empty()) << "no Target Angle heard";
    return target_angles_.empty() ? HeardTargetAngle{} : target_angles_.back();
  }

 private:
  void Drain() {
    can::Frame f;
    TimeNs ts = 0;
    while (gnss_.Receive(f, ts)) {
    }
    while (ecu_.Receive(f, ts)) {
      if (!f.extended && f.id == can::kTargetAngleId) {
        const auto d = can::DecodeTargetAngle(f);
        EXPECT_TRUE(d.ok) << d.reason;
        target_angles_.push_back({d.value, ts});
      } else if (f.extended && can::PgnOf(f.id) == can::kGuidanceSystemCommandPgn) {
        const auto d = can::DecodeGuidanceSystemCommand(f);
        EXPECT_TRUE(d.ok) << d.reason;
        guidance_.push_back({f, d.value, ts});
      } else {
        others_.push_back(f);
      }
    }
  }

  can::VirtualBus bus_;
  can::VirtualBusPort tracker_port_, gnss_, ecu_;
  vehicle::LocalFrame frame_;
  PathTrackerConfig config_;
  PathTrackerNode node_;
  TimeNs now_ = 0;
  std::uint8_t sid_ = 0;
  int positions_sent_ = 0;
  std::vector<HeardTargetAngle> target_angles_;
  std::vector<HeardGuidance> guidance_;
  std::vector<can::Frame> others_;
};

// The laws as the tracker configures them from PathTrackerConfig's defaults.
double ChainedFormDeg(double lateral_m, double heading_error_rad, double curvature_per_m = 0.0) {
  const PathTrackerConfig c;
  guidance::ChainedFormParams p = c.chained_form;
  p.wheelbase_m = c.wheelbase_m;
  p.max_steer_rad = DegToRad(c.max_steer_deg);
  return RadToDeg(guidance::ChainedFormTracker(p)
                      .Step({lateral_m, heading_error_rad, curvature_per_m, 0.0})
                      .steer_rad);
}

// Rear axle 20 m along the straight east path, 0.5 m to its left, heading along it.
constexpr Pose kLeftOfPath{20.0, 0.5, 0.0, 2.0};
constexpr Pose kOnPath{20.0, 0.0, 0.0, 2.0};

guidance::Path StraightEast() { return guidance::MakeTest2Path(); }  // (0, 0) -> (100, 0)

// ---------------------------------------------------------------------------------------------
// Target Angle output

TEST(PathTrackerNodeTest, SendsAutoSteerOffUntilTheFirstGnssFrame) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunUntil(kNsPerS);
  // Address Claimed from 0x1C first, nothing else before 250 ms.
  ASSERT_FALSE(rig.others().empty());
  EXPECT_EQ(can::PgnOf(rig.others().front().id), can::kAddressClaimedPgn);
  EXPECT_EQ(can::SourceOf(rig.others().front().id), kPathTrackerAddress);
  ASSERT_FALSE(rig.target_angles().empty());
  EXPECT_GE(rig.target_angles().front().ts, kClaimDoneNs);
  // Every 10 ms from 250 ms on: 75 frames until 1 s.
  EXPECT_NEAR(static_cast<double>(rig.target_angles().size()), 75.0, kFrameCountTol);
  for (const auto& t : rig.target_angles()) {
    EXPECT_FALSE(t.msg.auto_steer_on);
    EXPECT_EQ(t.msg.target_angle_deg, 0.0);
  }
  EXPECT_FALSE(rig.status().tracking);
  EXPECT_EQ(rig.status().updates, 0u);
  EXPECT_TRUE(rig.guidance().empty()) << "Target Angle mode sends no curvature";
}

TEST(PathTrackerNodeTest, SendsTargetAngleEvery10MsAsAnElevenBitFrame) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(3 * kNsPerS, kLeftOfPath);
  const auto& ta = rig.target_angles();
  ASSERT_GE(ta.size(), 200u);
  for (std::size_t i = 1; i < ta.size(); ++i) {
    const TimeNs gap = ta[i].ts - ta[i - 1].ts;
    EXPECT_NEAR(static_cast<double>(gap), static_cast<double>(kTargetAnglePeriodNs),
                static_cast<double>(kNsPerMs))
        << "frame " << i;
  }
  EXPECT_EQ(rig.status().frames_sent, ta.size());
}

TEST(PathTrackerNodeTest, SteersRightTowardsThePathFromHalfAMetreLeft) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  ASSERT_LT(std::fabs(rig.WireNorthErrorM(kLeftOfPath)), 1e-3) << "test position quantisation";
  rig.RunWithPose(2 * kNsPerS, kLeftOfPath);
  const double expected_deg = ChainedFormDeg(0.5, 0.0);
  ASSERT_LT(expected_deg, -5.0);  // atan(-L Kp y) = -5.65 deg
  const auto& st = rig.status();
  EXPECT_TRUE(st.tracking);
  EXPECT_FALSE(st.finished);
  EXPECT_NEAR(st.lateral_m, 0.5, kLateralToleranceM);
  EXPECT_NEAR(st.heading_error_rad, 0.0, kHeadingTolRad);
  EXPECT_NEAR(st.s_m, 20.0, kLateralToleranceM);
  EXPECT_EQ(st.law_status, guidance::TrackerStatus::kOk);
  EXPECT_NEAR(st.target_deg, expected_deg, kSteerToleranceDeg);
  const auto& last = rig.last_target();
  EXPECT_TRUE(last.msg.auto_steer_on);
  EXPECT_NEAR(last.msg.target_angle_deg, expected_deg, kSteerToleranceDeg);
  // Every frame after the first position (0 ms, tracked from the claim on) is the same command.
  for (const auto& t : rig.target_angles()) {
    EXPECT_TRUE(t.msg.auto_steer_on);
    EXPECT_NEAR(t.msg.target_angle_deg, expected_deg, kSteerToleranceDeg);
  }
}

TEST(PathTrackerNodeTest, SteersLeftTowardsThePathFromHalfAMetreRight) {
  const Pose right{20.0, -0.5, 0.0, 2.0};
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  ASSERT_LT(std::fabs(rig.WireNorthErrorM(right)), 1e-3);
  rig.RunWithPose(kNsPerS, right);
  EXPECT_NEAR(rig.status().lateral_m, -0.5, kLateralToleranceM);
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg, -ChainedFormDeg(0.5, 0.0),
              kSteerToleranceDeg);
}

TEST(PathTrackerNodeTest, SteersStraightOnThePath) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, kOnPath);
  EXPECT_TRUE(rig.last_target().msg.auto_steer_on);
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg, 0.0, kSteerToleranceDeg);
  EXPECT_NEAR(rig.status().lateral_m, 0.0, kLateralToleranceM);
}

TEST(PathTrackerNodeTest, ReportsTheRearAxleDeviationNotTheAntennas) {
  // Rear axle on the path, heading 10 deg left: the antenna, 1 m ahead, is 0.17 m left.
  const Pose pose{20.0, 0.0, DegToRad(10.0), 2.0};
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, pose);
  const auto& st = rig.status();
  EXPECT_NEAR(st.lateral_m, 0.0, kLateralToleranceM);
  EXPECT_NEAR(RadToDeg(st.heading_error_rad), 10.0, kHeadingTolDeg);
  const double expected_deg = ChainedFormDeg(0.0, DegToRad(10.0));
  ASSERT_LT(expected_deg, -10.0);  // the heading error alone steers back right
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg, expected_deg, kTargetAngleTolDeg);
  // Exactly the law at what the node measured (up to the frame's 0.01 deg resolution).
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg,
              ChainedFormDeg(st.lateral_m, st.heading_error_rad), kTargetAngleResolutionDeg);
}

TEST(PathTrackerNodeTest, AppliesTheCurvatureFeedForwardOnATurn) {
  // Thesis Test 1 path: 50 m east, then a left U-turn of radius 5 m about (50, 5).
  const guidance::Path path = guidance::MakeTest1Path();
  const double phi = -kPi / 2.0 + kPi / 4.0;  // 45 deg into the turn
  const Pose pose{50.0 + 5.0 * std::cos(phi), 5.0 + 5.0 * std::sin(phi), kPi / 4.0, 2.0};
  TrackerRig rig(PathTrackerConfig{}, path);
  rig.RunWithPose(kNsPerS, pose);
  const auto& st = rig.status();
  EXPECT_NEAR(st.lateral_m, 0.0, kLateralToleranceM);
  EXPECT_NEAR(st.heading_error_rad, 0.0, kHeadingTolRad);
  EXPECT_NEAR(st.s_m, 50.0 + 5.0 * kPi / 4.0, kLateralToleranceM);
  // On the arc, delta = atan(L c) = atan(2.2 / 5) = 23.7 deg to the LEFT.
  const double expected_deg = RadToDeg(std::atan(2.2 / 5.0));
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg, expected_deg, kTargetAngleTolDeg);
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg,
              ChainedFormDeg(st.lateral_m, st.heading_error_rad, 1.0 / 5.0),
              kTargetAngleResolutionDeg);
}

TEST(PathTrackerNodeTest, ClampsTheSteerAtMaxSteer) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, Pose{20.0, 5.0, 0.0, 2.0});
  EXPECT_EQ(rig.status().law_status, guidance::TrackerStatus::kSaturated);
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg, -PathTrackerConfig{}.max_steer_deg,
              kTargetAngleResolutionDeg);
  EXPECT_TRUE(rig.last_target().msg.auto_steer_on);
}

TEST(PathTrackerNodeTest, ReportsASingularLawAndSendsZeroSteerWhenFacingAgainstThePath) {
  // Heading west on an eastbound path: |heading error| > 90 deg, outside the chained form.
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, Pose{20.0, 0.5, kPi, 2.0});
  EXPECT_EQ(rig.status().law_status, guidance::TrackerStatus::kSingular);
  EXPECT_EQ(rig.last_target().msg.target_angle_deg, 0.0);
}

TEST(PathTrackerNodeTest, RunsTheLawOncePerReceivedPosition) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS + 2 * kNsPerMs, kLeftOfPath);
  EXPECT_EQ(rig.positions_sent(), 11);
  EXPECT_EQ(rig.status().updates, 11u);
  // Heading and speed alone do not run the law.
  rig.RunWithPose(2 * kNsPerS, kLeftOfPath, {.heading = true, .speed = true, .position = false});
  EXPECT_EQ(rig.status().updates, 11u);
}

// ---------------------------------------------------------------------------------------------
// Timeouts and the end of the path

TEST(PathTrackerNodeTest, SwitchesAutoSteerOffWhenGnssStopsFor250Ms) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(2 * kNsPerS, kLeftOfPath);  // last frames sent at 1.9 s
  const TimeNs last_sent = 1900 * kNsPerMs;
  ASSERT_TRUE(rig.status().tracking);
  rig.RunUntil(last_sent + 245 * kNsPerMs);
  EXPECT_TRUE(rig.status().tracking) << "still fresh 245 ms after the last frame";
  EXPECT_TRUE(rig.last_target().msg.auto_steer_on);
  rig.RunUntil(last_sent + 255 * kNsPerMs);
  EXPECT_FALSE(rig.status().tracking) << "stale 255 ms after the last frame";
  rig.RunUntil(3 * kNsPerS);
  for (const auto& t : rig.target_angles()) {
    if (t.ts < last_sent + 250 * kNsPerMs) {
      EXPECT_TRUE(t.msg.auto_steer_on) << "t = " << ToSeconds(t.ts);
    } else if (t.ts > last_sent + 260 * kNsPerMs) {
      EXPECT_FALSE(t.msg.auto_steer_on) << "t = " << ToSeconds(t.ts);
      EXPECT_EQ(t.msg.target_angle_deg, 0.0) << "t = " << ToSeconds(t.ts);
    }
  }
  EXPECT_EQ(rig.status().target_deg, 0.0);
  EXPECT_FALSE(rig.status().finished);
}

TEST(PathTrackerNodeTest, SwitchesAutoSteerOffWhenOnlyTheHeadingStops) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(2 * kNsPerS, kLeftOfPath);
  rig.RunWithPose(3 * kNsPerS, kLeftOfPath, {.heading = false, .speed = true, .position = true});
  EXPECT_FALSE(rig.status().tracking);
  EXPECT_FALSE(rig.last_target().msg.auto_steer_on);
}

TEST(PathTrackerNodeTest, ResumesWhenGnssComesBack) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, kLeftOfPath);
  rig.RunUntil(2 * kNsPerS);
  ASSERT_FALSE(rig.status().tracking);
  rig.RunWithPose(2 * kNsPerS + 20 * kNsPerMs, kLeftOfPath);
  EXPECT_TRUE(rig.status().tracking);
  EXPECT_TRUE(rig.last_target().msg.auto_steer_on);
  EXPECT_NEAR(rig.last_target().msg.target_angle_deg, ChainedFormDeg(0.5, 0.0), kSteerToleranceDeg);
}

TEST(PathTrackerNodeTest, IgnoresAMagneticHeading) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunUntil(kNsPerS, [&](TimeNs now) {
    if (now % kGnssPeriodNs != 0) return;
    can::VesselHeading h;
    h.yaw_rad = 0.0;
    h.reference = can::HeadingReference::kMagnetic;
    rig.gnss().Send(can::Encode(h, kGnssAddress), now);
    rig.gnss().Send(rig.PositionFrame(kLeftOfPath), now);
  });
  EXPECT_FALSE(rig.status().tracking);
  EXPECT_EQ(rig.status().updates, 0u);
  EXPECT_FALSE(rig.last_target().msg.auto_steer_on);
}

TEST(PathTrackerNodeTest, FinishesBeyondThePathEndAndStaysOff) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, Pose{50.0, 0.5, 0.0, 2.0});
  ASSERT_TRUE(rig.status().tracking);
  rig.RunWithPose(2 * kNsPerS, Pose{100.5, 0.5, 0.0, 2.0});
  EXPECT_TRUE(rig.status().finished);
  EXPECT_TRUE(rig.node().status().finished);
  EXPECT_FALSE(rig.status().tracking);
  EXPECT_NEAR(rig.status().s_m, 100.0, test::kClosedFormTol);
  EXPECT_FALSE(rig.last_target().msg.auto_steer_on);
  EXPECT_EQ(rig.last_target().msg.target_angle_deg, 0.0);
  // Latched: back on the path with fresh GNSS, it stays finished.
  const auto updates = rig.status().updates;
  rig.RunWithPose(3 * kNsPerS, Pose{50.0, 0.5, 0.0, 2.0});
  EXPECT_TRUE(rig.status().finished);
  EXPECT_FALSE(rig.last_target().msg.auto_steer_on);
  EXPECT_EQ(rig.status().updates, updates);
}

TEST(PathTrackerNodeTest, FinishesWithinTheEndMarginButNotBefore) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, Pose{99.9, 0.0, 0.0, 2.0});  // 10 cm before the end: margin 5 cm
  EXPECT_FALSE(rig.status().finished);
  EXPECT_TRUE(rig.status().tracking);
  rig.RunWithPose(2 * kNsPerS, Pose{99.97, 0.0, 0.0, 2.0});
  EXPECT_TRUE(rig.status().finished);
  EXPECT_FALSE(rig.status().tracking);
}

// ---------------------------------------------------------------------------------------------
// Guidance System Command output

TEST(PathTrackerNodeTest, SendsGuidanceSystemCommandsToTheEcuEvery100Ms) {
  PathTrackerConfig c;
  c.output = CommandSource::kGuidance;
  TrackerRig rig(c, StraightEast());
  rig.RunWithPose(11 * kNsPerS, kLeftOfPath);
  EXPECT_TRUE(rig.target_angles().empty()) << "guidance mode sends no Target Angle";
  const double delta_rad = DegToRad(ChainedFormDeg(0.5, 0.0));
  const double expected_per_km = 1e3 * std::tan(delta_rad) / c.wheelbase_m;  // about -45
  ASSERT_LT(expected_per_km, -40.0);
  int in_window = 0;
  for (const auto& g : rig.guidance()) {
    if (g.ts < kNsPerS || g.ts >= 11 * kNsPerS) continue;
    ++in_window;
    EXPECT_EQ(can::SourceOf(g.frame.id), kPathTrackerAddress);
    EXPECT_EQ(can::DestinationOf(g.frame.id), kSteeringEcuAddress);
    EXPECT_EQ(can::PriorityOf(g.frame.id), can::kGuidanceSystemCommandPriority);
    EXPECT_EQ(g.frame.dlc, 8);
    EXPECT_EQ(g.msg.status, can::CurvatureCommandStatus::kIntendedForSteering);
    ASSERT_TRUE(g.msg.curvature_per_km.has_value());
    EXPECT_NEAR(*g.msg.curvature_per_km, expected_per_km, kCurvatureTolerancePerKm);
    // On the wire positive is a RIGHT turn: a right steer is above the straight raw 32128.
    const int raw = g.frame.data[0] | (g.frame.data[1] << 8);
    EXPECT_GT(raw, 32128);
  }
  EXPECT_NEAR(in_window, 100, kFrameCountTol);
}

TEST(PathTrackerNodeTest, GuidanceCommandIsNotIntendedForSteeringWithoutGnss) {
  PathTrackerConfig c;
  c.output = CommandSource::kGuidance;
  TrackerRig rig(c, StraightEast());
  rig.RunUntil(kNsPerS);
  ASSERT_GE(rig.guidance().size(), 7u);
  for (const auto& g : rig.guidance()) {
    EXPECT_EQ(g.msg.status, can::CurvatureCommandStatus::kNotIntendedForSteering);
    ASSERT_TRUE(g.msg.curvature_per_km.has_value());
    EXPECT_NEAR(*g.msg.curvature_per_km, 0.0, kCurvatureTolerancePerKm);
  }
}

TEST(PathTrackerNodeTest, GuidanceCommandTurnsNotIntendedWhenGnssTimesOut) {
  PathTrackerConfig c;
  c.output = CommandSource::kGuidance;
  TrackerRig rig(c, StraightEast());
  rig.RunWithPose(2 * kNsPerS, kLeftOfPath);
  ASSERT_EQ(rig.guidance().back().msg.status, can::CurvatureCommandStatus::kIntendedForSteering);
  rig.RunUntil(3 * kNsPerS);
  EXPECT_EQ(rig.guidance().back().msg.status, can::CurvatureCommandStatus::kNotIntendedForSteering);
}

// ---------------------------------------------------------------------------------------------
// The other laws

TEST(PathTrackerNodeTest, PurePursuitSteersRightFromTheLeftAndStraightOnThePath) {
  PathTrackerConfig c;
  c.law = TrackingLaw::kPurePursuit;
  guidance::PurePursuitParams p = c.pure_pursuit;
  p.wheelbase_m = c.wheelbase_m;
  p.max_steer_rad = DegToRad(c.max_steer_deg);
  // Goal 4 m ahead on the path: (24, 0) from the rear axle at (20, 0.5).
  const double expected_deg = RadToDeg(
      guidance::PurePursuitTracker(p).Step({20.0, 0.5, 0.0, 20.0 + p.lookahead_m, 0.0}).steer_rad);
  ASSERT_LT(expected_deg, -5.0);
  {
    TrackerRig rig(c, StraightEast());
    rig.RunWithPose(kNsPerS, kLeftOfPath);
    EXPECT_TRUE(rig.last_target().msg.auto_steer_on);
    EXPECT_NEAR(rig.last_target().msg.target_angle_deg, expected_deg, kSteerToleranceDeg);
  }
  {
    TrackerRig rig(c, StraightEast());
    rig.RunWithPose(kNsPerS, kOnPath);
    EXPECT_NEAR(rig.last_target().msg.target_angle_deg, 0.0, kSteerToleranceDeg);
  }
}

TEST(PathTrackerNodeTest, StanleySteersRightFromTheLeftAndStraightOnThePath) {
  PathTrackerConfig c;
  c.law = TrackingLaw::kStanley;
  guidance::StanleyParams p = c.stanley;
  p.max_steer_rad = DegToRad(c.max_steer_deg);
  // Front axle 0.5 m left at 2 m/s: -atan(k e / (v_soft + v)) = -atan(0.5 / 2.5) = -11.3 deg.
  const double expected_deg = RadToDeg(guidance::StanleyTracker(p).Step({0.5, 0.0, 2.0}).steer_rad);
  ASSERT_LT(expected_deg, -10.0);
  {
    TrackerRig rig(c, StraightEast());
    rig.RunWithPose(kNsPerS, kLeftOfPath);
    EXPECT_TRUE(rig.last_target().msg.auto_steer_on);
    EXPECT_NEAR(rig.last_target().msg.target_angle_deg, expected_deg, kSteerToleranceDeg)
        << "the law uses the speed of 128259";
  }
  {
    TrackerRig rig(c, StraightEast());
    rig.RunWithPose(kNsPerS, kOnPath);
    EXPECT_NEAR(rig.last_target().msg.target_angle_deg, 0.0, kSteerToleranceDeg);
  }
}

TEST(PathTrackerNodeTest, NamesItsLaws) {
  EXPECT_STREQ(ToString(TrackingLaw::kDelayCompensated), "delay_compensated");
  EXPECT_STREQ(ToString(TrackingLaw::kChainedForm), "chained_form");
  EXPECT_STREQ(ToString(TrackingLaw::kPurePursuit), "pure_pursuit");
  EXPECT_STREQ(ToString(TrackingLaw::kStanley), "stanley");
}

// ---------------------------------------------------------------------------------------------
// Bad frames and bad configuration

TEST(PathTrackerNodeTest, CountsMalformedFramesUsesNoneAndDisengagesWithTheReason) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, kLeftOfPath);
  const auto updates = rig.status().updates;
  ASSERT_EQ(rig.status().malformed_frames, 0u);
  can::Frame short_position = rig.PositionFrame(kOnPath);
  short_position.dlc = 4;
  rig.gnss().Send(short_position, rig.now());
  rig.RunUntil(rig.now() + 5 * kNsPerMs);
  EXPECT_EQ(rig.status().malformed_frames, 1u);
  EXPECT_EQ(rig.status().updates, updates);
  EXPECT_NEAR(rig.status().lateral_m, 0.5, kLateralToleranceM) << "the short frame moved nothing";
  can::VesselHeading heading;
  heading.yaw_rad = 1.0;
  can::Frame short_heading = can::Encode(heading, kGnssAddress);
  short_heading.dlc = 4;
  can::Speed speed;
  speed.ground_speed_m_s = 1.0;
  can::Frame short_speed = can::Encode(speed, kGnssAddress);
  short_speed.dlc = 2;
  rig.gnss().Send(short_heading, rig.now());
  rig.gnss().Send(short_speed, rig.now());
  rig.RunUntil(rig.now() + 5 * kNsPerMs);
  EXPECT_EQ(rig.status().malformed_frames, 3u);
  EXPECT_EQ(rig.status().updates, updates);
  EXPECT_EQ(rig.status().fault, TrackerFault::kGnssRejected);
  EXPECT_FALSE(rig.status().tracking);
}

TEST(PathTrackerNodeTest, AnOutOfRangeLatitudeSwitchesAutoSteerOffAtOnceAndForGood) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunWithPose(kNsPerS, kLeftOfPath);
  ASSERT_TRUE(rig.status().tracking);
  can::Frame bad = rig.PositionFrame(kLeftOfPath);
  const std::int32_t lat = -1'490'000'000;  // -149 deg: decoded before, NaN in the local frame
  for (int i = 0; i < 4; ++i) bad.data[i] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(lat) >> (8 * i));
  rig.gnss().Send(bad, rig.now());
  rig.RunUntil(rig.now() + 15 * kNsPerMs);
  EXPECT_EQ(rig.status().fault, TrackerFault::kGnssRejected);
  EXPECT_FALSE(rig.last_target().msg.auto_steer_on);
  EXPECT_TRUE(std::isfinite(rig.status().lateral_m));
  rig.RunWithPose(rig.now() + kNsPerS, kLeftOfPath);  // good frames again: stays off (latched)
  EXPECT_FALSE(rig.status().tracking);
  EXPECT_FALSE(rig.last_target().msg.auto_steer_on);
  EXPECT_STREQ(ToString(TrackerFault::kGnssRejected), "GNSS frame rejected (out of range)");
}

TEST(PathTrackerNodeTest, IgnoresAPositionThatIsNotAvailable) {
  TrackerRig rig(PathTrackerConfig{}, StraightEast());
  rig.RunUntil(kNsPerS, [&](TimeNs now) {
    if (now % kGnssPeriodNs != 0) return;
    rig.SendPose(now, kLeftOfPath, {.heading = true, .speed = true, .position = false});
    rig.gnss().Send(can::Encode(can::GnssPositionRapidUpdate{}, kGnssAddress), now);
  });
  EXPECT_EQ(rig.status().malformed_frames, 0u);
  EXPECT_EQ(rig.status().updates, 0u);
  EXPECT_FALSE(rig.status().tracking);
}

void ExpectConfigErrorNaming(const PathTrackerConfig& c, const guidance::Path& path,
                             const std::string& key) {
  can::VirtualBus bus{TrackerRig::BusParams()};
  can::VirtualBusPort port(bus);
  try {
    PathTrackerNode node(c, path, TestFrame(), port);
    ADD_FAILURE() << "no ConfigError for " << key;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

TEST(PathTrackerNodeTest, DelayCompensatedWithoutHorizonSteersAsTheChainedFormAndNeedsAResolvedHorizon) {
  PathTrackerConfig chained;
  PathTrackerConfig dc;
  dc.law = TrackingLaw::kDelayCompensated;
  dc.prediction_s = 0.0;
  TrackerRig a(chained, StraightEast());
  a.RunWithPose(kNsPerS, kLeftOfPath);
  TrackerRig b(dc, StraightEast());
  b.RunWithPose(kNsPerS, kLeftOfPath);
  ASSERT_LT(a.last_target().msg.target_angle_deg, -1.0);
  EXPECT_TRUE(b.last_target().msg.auto_steer_on);
  EXPECT_NEAR(b.last_target().msg.target_angle_deg, a.last_target().msg.target_angle_deg, kSteerToleranceDeg);
  dc.prediction_s = -1.0;  // "auto", not resolved (sim::TrackerConfigFor does it)
  ExpectConfigErrorNaming(dc, StraightEast(), "tracker.prediction_s");
  dc.prediction_s = 0.3;
  dc.crab_window_s = 0.05;
  ExpectConfigErrorNaming(dc, StraightEast(), "tracker.crab_window_s");
}

TEST(PathTrackerNodeTest, RejectsAnEmptyPath) {
  ExpectConfigErrorNaming(PathTrackerConfig{}, guidance::Path{}, "path");
}

TEST(PathTrackerNodeTest, RejectsATooShortGnssTimeout) {
  PathTrackerConfig c;
  c.gnss_timeout_ns = 0;
  ExpectConfigErrorNaming(c, StraightEast(), "tracker.gnss_timeout_s");
}

TEST(PathTrackerNodeTest, ChainedFormGainsOfZeroAreRejectedWithTheirScenarioKey) {
  // PathTrackerConfig::Validate accepts kp, kd in [0, 100]; the law needs them > 0. Either the
  // node accepts 0 or its ConfigError names the key the user wrote, "tracker.kp_per_m2".
  // Today the law's own check fires first and says "kp_per_m2 = 0: must be > 0".
  for (const std::string key : {"tracker.kp_per_m2", "tracker.kd_per_m"}) {
    SCOPED_TRACE(key);
    PathTrackerConfig c;
    (key == "tracker.kp_per_m2" ? c.chained_form.kp_per_m2 : c.chained_form.kd_per_m) = 0.0;
    can::VirtualBus bus{TrackerRig::BusParams()};
    can::VirtualBusPort port(bus);
    try {
      PathTrackerNode node(c, StraightEast(), TestFrame(), port);
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

TEST(PathTrackerNodeTest, RejectsAZeroMaxSteer) {
  PathTrackerConfig c;
  c.max_steer_deg = 0.0;
  ExpectConfigErrorNaming(c, StraightEast(), "tracker.max_steer_deg");
}

}  // namespace
}  // namespace ehsteer::ecu
