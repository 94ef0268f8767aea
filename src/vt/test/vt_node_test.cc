#include "vt/vt_node.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "can/j1939.h"
#include "can/messages.h"
#include "can/virtual_bus.h"
#include "common/error.h"
#include "common/units.h"
#include "ecu/network.h"

namespace ehsteer::vt {
namespace {

constexpr TimeNs kClaimDoneNs = 250 * kNsPerMs;
constexpr std::uint32_t kThesisSwitchId = 0x0CAD1938;  // docs/system.md 8
constexpr double kLat0Deg = 37.54, kLon0Deg = 127.08;
// Wire resolutions: 0.01 m/s speed, 1e-4 rad heading, 0.01 deg angles, 1e-7 deg lat/lon.
constexpr double kSpeedTolKmh = 0.036 / 2 + 1e-9;
constexpr double kHeadingTolDeg = 0.003;
constexpr double kAngleTolDeg = 0.005 + 1e-9;
constexpr double kLatLonTolDeg = 0.5e-7 + 1e-12;
constexpr double kPositionTolM = 0.01;  // 1e-7 deg is 1.1 cm
// The switch's 100 ms repeat, sent on the 1 ms node tick and stamped at the end of its frame.
constexpr double kRepeatJitterS = 0.0015;
// The steered angle shown from the curvature: 0.25 /km curvature steps at L = 2.2 m are 0.03 deg.
constexpr double kCurvatureStepTolDeg = 0.04;

can::GuidanceMachineStatus ReadyStatus() {
  can::GuidanceMachineStatus m;
  m.estimated_curvature_per_km = 0.0;
  m.mechanical_system_lockout = can::TwoBitStatus::kNo;
  m.steering_system_readiness = can::TwoBitStatus::kYes;
  m.request_reset_command_status = can::TwoBitStatus::kNo;
  m.guidance_limit_status = can::GuidanceLimitStatus::kNotLimited;
  m.exit_reason = can::GuidanceExitReason::kAllClear;
  return m;
}

can::GuidanceMachineStatus FaultStatus(can::GuidanceExitReason why) {
  can::GuidanceMachineStatus m = ReadyStatus();
  m.steering_system_readiness = can::TwoBitStatus::kNo;
  m.request_reset_command_status = can::TwoBitStatus::kYes;
  m.guidance_limit_status = can::GuidanceLimitStatus::kNonRecoverableFault;
  m.exit_reason = why;
  return m;
}

struct Heard {
  can::Frame frame;
  TimeNs ts = 0;
};

// The VT on two virtual channels, with a fake steering ECU, tracker, GNSS and sensor that
// send raw frames, and a spy port that records everything on channel 1.
class VtNodeTest : public ::testing::Test {
 protected:
  VtNodeTest()
      : bus1_({.bit_rate_bps = ecu::kChannel1BitRate, .channel = 1}),
        bus2_({.bit_rate_bps = ecu::kChannel2BitRate, .channel = 2}),
        vt1_(bus1_),
        vt2_(bus2_),
        other1_(bus1_.Attach()),
        other2_(bus2_.Attach()),
        spy_(bus1_.Attach()) {}

  void Make(bool with_ch2 = true, const guidance::Path& path = {}) {
    VtNodeConfig c;
    c.antenna_forward_m = 0.0;
    node_ = std::make_unique<VtNode>(c, vt1_, with_ch2 ? &vt2_ : nullptr, path,
                                     vehicle::LocalFrame(kLat0Deg, kLon0Deg, 0.0));
  }

  /// Runs 1 ms steps in (now_, to]; `each(t)` may send frames from the fake nodes.
  void RunTo(TimeNs to, const std::function<void(TimeNs)>& each = {}) {
    while (now_ < to) {
      now_ += kNsPerMs;
      bus1_.AdvanceTo(now_);
      bus2_.AdvanceTo(now_);
      if (each) each(now_);
      node_->Tick(now_);
      can::Frame f;
      TimeNs ts = 0;
      while (bus1_.Receive(spy_, f, ts)) heard_.push_back({f, ts});
      while (bus1_.Receive(other1_, f, ts)) {
      }
      while (bus2_.Receive(other2_, f, ts)) {
      }
    }
  }
  void Send1(const can::Frame& f) { bus1_.Send(other1_, f, now_); }
  void Send2(const can::Frame& f) { bus2_.Send(other2_, f, now_); }
  /// The fake ECU's Guidance Machine Status every 100 ms.
  std::function<void(TimeNs)> EcuSends(const can::GuidanceMachineStatus& m) {
    return [this, m](TimeNs t) {
      if (t % (100 * kNsPerMs) == 0) Send1(can::Encode(m, ecu::kSteeringEcuAddress));
    };
  }
  std::vector<Heard> Switches() const {
    std::vector<Heard> out;
    for (const auto& h : heard_) {
      if (h.frame.extended && h.frame.id == kThesisSwitchId) out.push_back(h);
    }
    return out;
  }

  can::VirtualBus bus1_, bus2_;
  can::VirtualBusPort vt1_, vt2_;
  int other1_, other2_, spy_;
  std::unique_ptr<VtNode> node_;
  TimeNs now_ = 0;
  std::vector<Heard> heard_;
};

TEST_F(VtNodeTest, ClaimsAddress0x38WithItsNameBeforeSendingAnythingElse) {
  Make();
  RunTo(kClaimDoneNs + 50 * kNsPerMs);
  ASSERT_FALSE(heard_.empty());
  const can::Frame& first = heard_.front().frame;
  ASSERT_TRUE(first.extended);
  EXPECT_EQ(can::PgnOf(first.id), can::kAddressClaimedPgn);
  EXPECT_EQ(can::SourceOf(first.id), 0x38);
  const auto claim = can::DecodeAddressClaimed(first);
  ASSERT_TRUE(claim);
  EXPECT_EQ(claim.value.name, VtNodeConfig{}.name);
  EXPECT_EQ(claim.value.name.function, 29);  // ISO 11783 function: virtual terminal
  const auto sw = Switches();
  ASSERT_FALSE(sw.empty());
  EXPECT_GE(sw.front().ts, kClaimDoneNs);  // nothing before the contention window closed
  EXPECT_EQ(node_->view().claim, can::AddressClaimer::State::kClaimed);
  EXPECT_EQ(node_->view().address, 0x38);
}

TEST_F(VtNodeTest, AnnouncesOffAsTheThesisThreeByteFrameAndRepeatsItEvery100Ms) {
  Make();
  RunTo(kClaimDoneNs + 1000 * kNsPerMs);
  const auto sw = Switches();
  ASSERT_GE(sw.size(), 10u);
  for (const auto& h : sw) {
    EXPECT_EQ(h.frame.dlc, 3);
    EXPECT_EQ(h.frame.data[0], 0x00);
    EXPECT_EQ(h.frame.data[1], 0x00);
    EXPECT_EQ(h.frame.data[2], 0x00);
  }
  for (std::size_t i = 1; i < sw.size(); ++i) {
    EXPECT_NEAR(ToSeconds(sw[i].ts - sw[i - 1].ts), 0.100, kRepeatJitterS);
  }
  const auto d = can::DecodeGuidanceSystemCommand(sw.front().frame);
  ASSERT_TRUE(d);  // a frame the steering ECU's decoder accepts
  EXPECT_EQ(d.value.status, can::CurvatureCommandStatus::kNotIntendedForSteering);
}

TEST_F(VtNodeTest, StartSends000001AtOnceAndRepeatsItStopSends000000) {
  Make();
  const auto ecu = EcuSends(ReadyStatus());
  RunTo(kClaimDoneNs + 300 * kNsPerMs, ecu);
  ASSERT_TRUE(node_->view().can_engage) << node_->view().cannot_engage;
  heard_.clear();
  const TimeNs pressed = now_;
  ASSERT_TRUE(node_->RequestAutoSteer(true, now_));
  RunTo(now_ + 1000 * kNsPerMs, ecu);
  // A frame already on the wire when the operator pressed may still arrive; from the first
  // frame of the new state on, every frame carries it.
  const auto from_first = [](const std::vector<Heard>& sw, std::uint8_t state) {
    std::size_t i = 0;
    while (i < sw.size() && sw[i].frame.data[2] != state) ++i;
    return std::vector<Heard>(sw.begin() + static_cast<std::ptrdiff_t>(i), sw.end());
  };
  auto sw = from_first(Switches(), 0x01);
  ASSERT_GE(sw.size(), 10u);
  EXPECT_LE(sw.front().ts - pressed, 2 * kNsPerMs);  // at once, not at the next period
  for (const auto& h : sw) {
    EXPECT_EQ(h.frame.dlc, 3);
    EXPECT_EQ(h.frame.data[0], 0x00);
    EXPECT_EQ(h.frame.data[1], 0x00);
    EXPECT_EQ(h.frame.data[2], 0x01);
  }
  heard_.clear();
  const TimeNs stopped = now_;
  ASSERT_TRUE(node_->RequestAutoSteer(false, now_));
  RunTo(now_ + 300 * kNsPerMs, ecu);
  sw = from_first(Switches(), 0x00);
  ASSERT_GE(sw.size(), 3u);
  EXPECT_LE(sw.front().ts - stopped, 2 * kNsPerMs);
  EXPECT_LE(Switches().size() - sw.size(), 1u);  // at most the one in flight
  for (const auto& h : sw) EXPECT_EQ(h.frame.data[2], 0x00);
  EXPECT_FALSE(node_->view().switch_on);
}

TEST_F(VtNodeTest, StartIsRefusedWhileTheEcuIsUnheardNotReadyOrInFault) {
  Make();
  RunTo(kClaimDoneNs + 300 * kNsPerMs);
  const char* why = "";
  EXPECT_FALSE(node_->RequestAutoSteer(true, now_, &why));
  EXPECT_NE(std::string(why).find("not heard"), std::string::npos) << why;

  can::GuidanceMachineStatus not_ready = ReadyStatus();
  not_ready.steering_system_readiness = can::TwoBitStatus::kNo;
  RunTo(now_ + 300 * kNsPerMs, EcuSends(not_ready));
  EXPECT_FALSE(node_->RequestAutoSteer(true, now_, &why));
  EXPECT_NE(std::string(why).find("not ready"), std::string::npos) << why;

  RunTo(now_ + 300 * kNsPerMs, EcuSends(FaultStatus(can::GuidanceExitReason::kFunctionFault)));
  EXPECT_FALSE(node_->RequestAutoSteer(true, now_, &why));
  EXPECT_NE(std::string(why).find("fault"), std::string::npos) << why;
  EXPECT_FALSE(node_->view().switch_on);
  for (const auto& h : Switches()) EXPECT_EQ(h.frame.data[2], 0x00);  // never sent "on"
  EXPECT_TRUE(node_->RequestAutoSteer(false, now_));                  // stop always works
}

TEST_F(VtNodeTest, FramesInBecomeTheViewWithTheirUnits) {
  Make();
  const vehicle::LocalFrame frame(kLat0Deg, kLon0Deg, 0.0);
  const vehicle::Geodetic g = frame.Reverse(12.0, -3.0, 0.0);
  RunTo(kClaimDoneNs, [&](TimeNs t) {
    if (t % (100 * kNsPerMs) != 0) return;
    can::Speed sp;
    sp.ground_speed_m_s = 2.0 / 3.6;
    Send1(can::Encode(sp, ecu::kGnssAddress));
    can::VesselHeading h;
    h.yaw_rad = can::YawFromHeading(DegToRad(100.0));
    Send1(can::Encode(h, ecu::kGnssAddress));
    Send1(can::Encode(can::GnssPositionRapidUpdate{g.lat_deg, g.lon_deg}, ecu::kGnssAddress));
    Send1(can::Encode(can::TargetAngle{true, -4.25}));
    Send2(can::Encode(can::SteeredWheelAngle{3.5}));
    Send2(can::Encode(can::AuxValveCommandFromSetPoint(-120), ecu::kSteeringEcuAddress));
  });
  const VtView& v = node_->view();
  EXPECT_NEAR(v.speed_m_s.value * 3.6, 2.0, kSpeedTolKmh);
  EXPECT_NEAR(v.heading_deg.value, 100.0, kHeadingTolDeg);
  EXPECT_NEAR(v.latitude_deg.value, g.lat_deg, kLatLonTolDeg);
  EXPECT_NEAR(v.longitude_deg.value, g.lon_deg, kLatLonTolDeg);
  EXPECT_NEAR(v.east_m.value, 12.0, kPositionTolM);
  EXPECT_NEAR(v.north_m.value, -3.0, kPositionTolM);
  EXPECT_NEAR(v.target_deg.value, -4.25, kAngleTolDeg);
  EXPECT_TRUE(v.target_requested);
  EXPECT_NEAR(v.steered_deg.value, 3.5, kAngleTolDeg);
  EXPECT_FALSE(v.steered_from_curvature);
  EXPECT_EQ(v.setpoint.value, -120.0);
  EXPECT_EQ(v.malformed_frames, 0u);
  EXPECT_GE(node_->TrackSize(), 1u);
  EXPECT_GE(node_->ChartSize(), 2u);
}

TEST_F(VtNodeTest, WithoutChannel2TheSteeredAngleComesFromTheEstimatedCurvature) {
  Make(/*with_ch2=*/false);
  can::GuidanceMachineStatus m = ReadyStatus();
  const double angle_deg = 6.0;
  m.estimated_curvature_per_km = 1e3 * std::tan(DegToRad(angle_deg)) / VtNodeConfig{}.wheelbase_m;
  RunTo(kClaimDoneNs, EcuSends(m));
  EXPECT_TRUE(node_->view().steered_from_curvature);
  // 0.25 /km curvature steps at L = 2.2 m: 0.03 deg.
  EXPECT_NEAR(node_->view().steered_deg.value, angle_deg, kCurvatureStepTolDeg);
  EXPECT_TRUE(std::isnan(node_->view().bus_load_ch2_pct));
}

TEST_F(VtNodeTest, MalformedFramesAreCountedAndChangeNothing) {
  Make();
  RunTo(kClaimDoneNs, [&](TimeNs t) {
    if (t != 100 * kNsPerMs) return;
    can::Frame bad = can::Encode(can::TargetAngle{true, 5.0});
    bad.data[0] = 0x07;  // a mode byte that is neither on nor off
    Send1(bad);
    can::Speed sp;
    sp.ground_speed_m_s = 1.0;
    can::Frame short_speed = can::Encode(sp, ecu::kGnssAddress);
    short_speed.dlc = 2;
    Send1(short_speed);
  });
  EXPECT_EQ(node_->view().malformed_frames, 2u);
  EXPECT_FALSE(node_->view().target_deg.Heard());
  EXPECT_FALSE(node_->view().speed_m_s.Heard());
}

TEST_F(VtNodeTest, EngagedOnlyWithTheSwitchOnTheTrackerRequestingAndTheEcuReady) {
  Make();
  bool requesting = true;
  const auto ecu = EcuSends(ReadyStatus());
  const auto all = [&](TimeNs t) {
    ecu(t);
    if (t % (10 * kNsPerMs) == 0) Send1(can::Encode(can::TargetAngle{requesting, 1.0}));
  };
  RunTo(kClaimDoneNs + 200 * kNsPerMs, all);
  EXPECT_EQ(node_->view().state, EngageState::kStandby);
  EXPECT_NE(std::string(node_->view().reason).find("press start"), std::string::npos);
  ASSERT_TRUE(node_->RequestAutoSteer(true, now_));
  RunTo(now_ + 50 * kNsPerMs, all);
  EXPECT_EQ(node_->view().state, EngageState::kEngaged) << node_->view().reason;
  requesting = false;
  RunTo(now_ + 50 * kNsPerMs, all);
  EXPECT_EQ(node_->view().state, EngageState::kStandby);
  EXPECT_NE(std::string(node_->view().reason).find("tracker"), std::string::npos)
      << node_->view().reason;
}

TEST_F(VtNodeTest, AnEcuFaultIsShownWithItsExitReasonInWords) {
  Make();
  RunTo(kClaimDoneNs + 200 * kNsPerMs,
        EcuSends(FaultStatus(can::GuidanceExitReason::kRemoteCommandTimeout)));
  EXPECT_EQ(node_->view().state, EngageState::kFault);
  EXPECT_STREQ(node_->view().reason, "steering ECU fault: remote command timed out");
  EXPECT_FALSE(node_->view().can_engage);
  EXPECT_STREQ(DescribeLimit(node_->view().status.guidance_limit_status), "non-recoverable fault");
}

TEST_F(VtNodeTest, ASilentEcuIsAFaultAndSwitchesTheVtOff) {
  Make();
  RunTo(kClaimDoneNs + 300 * kNsPerMs, EcuSends(ReadyStatus()));
  ASSERT_TRUE(node_->RequestAutoSteer(true, now_));
  RunTo(now_ + 500 * kNsPerMs);  // the ECU stops talking
  EXPECT_EQ(node_->view().state, EngageState::kFault);
  EXPECT_NE(std::string(node_->view().reason).find("silent"), std::string::npos);
  EXPECT_FALSE(node_->view().switch_on);
  EXPECT_STREQ(node_->view().last_auto_off, "steering ECU went silent");
  EXPECT_EQ(Switches().back().frame.data[2], 0x00);
  // It comes back: the VT stays off until the operator presses start again.
  RunTo(now_ + 300 * kNsPerMs, EcuSends(ReadyStatus()));
  EXPECT_FALSE(node_->view().switch_on);
  EXPECT_EQ(node_->view().state, EngageState::kStandby);
}

TEST_F(VtNodeTest, NoOperatorDisplayForTheTimeoutSwitchesAutoSteerOff) {
  Make();
  const auto ecu = EcuSends(ReadyStatus());
  node_->SetDisplays(1, now_);
  RunTo(kClaimDoneNs + 300 * kNsPerMs, ecu);
  ASSERT_TRUE(node_->RequestAutoSteer(true, now_));
  node_->SetDisplays(0, now_);
  RunTo(now_ + VtNodeConfig{}.display_timeout_ns - 10 * kNsPerMs, ecu);
  EXPECT_TRUE(node_->view().switch_on);
  RunTo(now_ + 20 * kNsPerMs, ecu);
  EXPECT_FALSE(node_->view().switch_on);
  EXPECT_STREQ(node_->view().last_auto_off, "no operator display connected");
}

TEST_F(VtNodeTest, CrossTrackErrorIsTheRearAxleCentresDistanceFromThePath) {
  guidance::Path path;
  path.AddLine(0.0, 0.0, 100.0, 0.0);  // east along the x axis
  Make(true, path);
  const vehicle::LocalFrame frame(kLat0Deg, kLon0Deg, 0.0);
  const vehicle::Geodetic g = frame.Reverse(20.0, 0.8, 0.0);
  RunTo(kClaimDoneNs, [&](TimeNs t) {
    if (t % (100 * kNsPerMs) != 0) return;
    can::VesselHeading h;
    h.yaw_rad = 0.0;
    Send1(can::Encode(h, ecu::kGnssAddress));
    Send1(can::Encode(can::GnssPositionRapidUpdate{g.lat_deg, g.lon_deg}, ecu::kGnssAddress));
  });
  ASSERT_TRUE(node_->view().path_known);
  EXPECT_NEAR(node_->view().cross_track_m.value, 0.8, kPositionTolM);  // left of the path: +
  EXPECT_NEAR(node_->view().path_s_m, 20.0, kPositionTolM);
}

TEST_F(VtNodeTest, BusLoadPerChannelCountsTheBitsHeardOverOneSecond) {
  Make();
  // 100 frames/s of 8 bytes on channel 2 (250 kbit/s) and the VT's own traffic on channel 1.
  RunTo(3 * kNsPerS, [&](TimeNs t) {
    if (t % (10 * kNsPerMs) == 0)
      Send2(can::Encode(can::AuxValveCommandFromSetPoint(0), ecu::kSteeringEcuAddress));
  });
  // An 8-byte extended frame is 131..160 bits: 100/s is 5.2..6.4 % of 250 kbit/s.
  EXPECT_GT(node_->view().bus_load_ch2_pct, 5.2);
  EXPECT_LT(node_->view().bus_load_ch2_pct, 6.4);
  // Channel 1: ten 3-byte switch frames a second (about 90 bits each) of 500 kbit/s.
  EXPECT_GT(node_->view().bus_load_ch1_pct, 0.1);
  EXPECT_LT(node_->view().bus_load_ch1_pct, 0.3);
}

TEST_F(VtNodeTest, LosingItsAddressToALowerNameIsAFaultAndNothingIsSwitched) {
  Make();
  RunTo(10 * kNsPerMs);
  can::Name lower = VtNodeConfig{}.name;
  lower.identity_number = 1;  // numerically lower: wins 0x38
  Send1(can::Encode(can::AddressClaimed{lower}, 0x38));
  RunTo(kClaimDoneNs + 500 * kNsPerMs, EcuSends(ReadyStatus()));
  EXPECT_EQ(node_->view().claim, can::AddressClaimer::State::kCannotClaim);
  EXPECT_EQ(node_->view().state, EngageState::kFault);
  EXPECT_FALSE(node_->RequestAutoSteer(true, now_));
  EXPECT_TRUE(Switches().empty());
}

TEST_F(VtNodeTest, ATrackersGuidanceCommandIsShownAsItsSteerAngle) {
  Make();
  const double angle_deg = -8.0;  // right
  const double kappa_per_km = 1e3 * std::tan(DegToRad(angle_deg)) / VtNodeConfig{}.wheelbase_m;
  RunTo(kClaimDoneNs, [&](TimeNs t) {
    if (t % (100 * kNsPerMs) != 0) return;
    Send1(can::Encode(
        can::GuidanceSystemCommand{kappa_per_km, can::CurvatureCommandStatus::kIntendedForSteering},
        ecu::kPathTrackerAddress, ecu::kSteeringEcuAddress));
  });
  EXPECT_TRUE(node_->view().target_requested);
  // 0.25 /km curvature steps at L = 2.2 m: 0.03 deg.
  EXPECT_NEAR(node_->view().target_deg.value, angle_deg, kCurvatureStepTolDeg);
}

TEST(VtNodeConfigTest, BadValuesAreRejectedNamingTheField) {
  VtNodeConfig c;
  c.switch_period_ns = 5 * kNsPerS;
  try {
    c.Validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("vt.switch_period_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ehsteer::vt
