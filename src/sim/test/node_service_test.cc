// HilRig::ServiceNodes ticks a node only when a frame waits for it or one of its own deadlines
// is due (the nodes' NextDueNs). That must give exactly what ticking every node every
// millisecond gives: a rig behind a pass-through PortInterposer cannot see its ports and ticks
// every node every call, as before; both rigs run side by side and must agree bit for bit at
// every plant step.
#include <gtest/gtest.h>

#include <vector>

#include "sim/hil_simulation.h"

namespace ehsteer::sim {
namespace {

class PassThrough final : public PortInterposer {
 public:
  can::CanPort& Wrap(NodeRole, can::CanPort& port) override { return port; }
};

// Every frame delivered on a bus, with its time and channel.
class Recorder final : public can::FrameSink {
 public:
  void OnFrame(const can::Frame& frame, TimeNs timestamp, int channel) override {
    frames.push_back({frame, timestamp, channel});
  }
  struct Entry {
    can::Frame frame;
    TimeNs t;
    int channel;
    bool operator==(const Entry&) const = default;
  };
  std::vector<Entry> frames;
};

struct Lane {
  explicit Lane(const SimConfig& c, PortInterposer* interposer)
      : bus1(ChannelParams(1)), bus2(ChannelParams(2)), rig(c, bus1, bus2, /*with_ecu=*/true, true, interposer) {
    bus1.AddSink(&recorder);
    bus2.AddSink(&recorder);
  }
  can::VirtualBus bus1, bus2;
  Recorder recorder;
  HilRig rig;
};

void ExpectSameRun(const SimConfig& c, double seconds, double reengage_s = -1.0) {
  PassThrough pass;
  Lane polled(c, &pass);
  Lane gated(c, nullptr);
  const TimeNs end = FromSeconds(seconds);
  const TimeNs reengage = reengage_s < 0 ? -1 : FromSeconds(reengage_s);
  const TimeNs dt = gated.rig.step_ns();
  int steps = 0;
  for (TimeNs now = 0; now <= end; now += dt) {
    for (Lane* l : {&polled, &gated}) {
      if (now % kNsPerMs == 0) {
        l->bus1.AdvanceTo(now);
        l->bus2.AdvanceTo(now);
        if (now == reengage) l->rig.Reengage(now);
        l->rig.ServiceNodes(now);
      }
      l->rig.StepPlant(now);
    }
    const auto& a = polled.rig.plant().outputs();
    const auto& b = gated.rig.plant().outputs();
    ASSERT_EQ(a.angle_deg, b.angle_deg) << "t = " << ToSeconds(now);
    ASSERT_EQ(a.measured_angle_deg, b.measured_angle_deg) << "t = " << ToSeconds(now);
    ASSERT_EQ(a.spool, b.spool) << "t = " << ToSeconds(now);
    ASSERT_EQ(a.p_a_pa, b.p_a_pa) << "t = " << ToSeconds(now);
    ASSERT_EQ(polled.rig.pved().spool_command(), gated.rig.pved().spool_command()) << "t = " << ToSeconds(now);
    ASSERT_EQ(polled.rig.pved().blocked(), gated.rig.pved().blocked()) << "t = " << ToSeconds(now);
    ASSERT_EQ(polled.rig.eps().motor_torque_nm(), gated.rig.eps().motor_torque_nm()) << "t = " << ToSeconds(now);
    const auto& ea = polled.rig.ecu()->status();
    const auto& eb = gated.rig.ecu()->status();
    ASSERT_EQ(ea.setpoint, eb.setpoint) << "t = " << ToSeconds(now);
    ASSERT_EQ(ea.state, eb.state) << "t = " << ToSeconds(now);
    ++steps;
  }
  EXPECT_EQ(steps, end / dt + 1);
  EXPECT_GT(steps, 1000);
  const auto& ea = polled.rig.ecu()->status();
  const auto& eb = gated.rig.ecu()->status();
  EXPECT_EQ(ea.commands_sent, eb.commands_sent);
  EXPECT_EQ(ea.status_sent, eb.status_sent);
  EXPECT_EQ(ea.fault, eb.fault);
  EXPECT_GT(ea.commands_sent, 20u);  // the loop really ran
  // Every frame on both channels, bit for bit and at the same time (the Estimated Flow frames
  // carry the plant's flow: the hand-over to the PVED-CC is checked here too).
  ASSERT_EQ(polled.recorder.frames.size(), gated.recorder.frames.size());
  EXPECT_GT(gated.recorder.frames.size(), 100u);
  for (std::size_t i = 0; i < gated.recorder.frames.size(); ++i) {
    ASSERT_EQ(polled.recorder.frames[i], gated.recorder.frames[i]) << "frame " << i;
  }
  EXPECT_EQ(ea.state, ecu::EcuState::kActive);
  for (auto [pa, pb] : {std::pair{&polled.bus1, &gated.bus1}, std::pair{&polled.bus2, &gated.bus2}}) {
    EXPECT_EQ(pa->Stats().frames_delivered, pb->Stats().frames_delivered);
    EXPECT_EQ(pa->Stats().busy_ns, pb->Stats().busy_ns);
    EXPECT_EQ(pa->Stats().rx_overflows, pb->Stats().rx_overflows);
    ASSERT_EQ(pa->PortCount(), pb->PortCount());
    for (int p = 0; p < pa->PortCount(); ++p) {
      EXPECT_EQ(pa->StatsOf(p).frames_sent, pb->StatsOf(p).frames_sent) << "port " << p;
      EXPECT_EQ(pa->StatsOf(p).frames_received, pb->StatsOf(p).frames_received) << "port " << p;
      EXPECT_EQ(pa->RxPending(p), pb->RxPending(p)) << "port " << p;
    }
  }
}

SimConfig HilSine() {
  SimConfig c;
  c.load.kind = LoadKind::kHil;
  return c;
}

TEST(NodeServiceTest, HilSineIsBitIdenticalToTickingEveryNodeEveryMillisecond) {
  ExpectSameRun(HilSine(), 4.0);
}

TEST(NodeServiceTest, GuidanceCommandsAndAReengageAreBitIdentical) {
  auto c = HilSine();
  c.ecu.command_source = ecu::CommandSource::kGuidance;
  ExpectSameRun(c, 4.0, /*reengage_s=*/2.0);
}

TEST(NodeServiceTest, ALateEcuStartIsBitIdentical) {
  // Frames wait on the ECU's ports for 0.4 s before its first tick.
  auto c = HilSine();
  c.ecu_phase_s = 0.4;
  ExpectSameRun(c, 3.0);
}

TEST(NodeServiceTest, AValveThatTimesOutBetweenCommandsIsBitIdentical) {
  // Commands every 100 ms, the PVED-CC's timeout 55 ms: it blocks between commands, at the
  // poll its NextDueNs names.
  auto c = HilSine();
  c.ecu.control_period_ns = 100 * kNsPerMs;
  c.ecu.wheel_angle_timeout_ns = 200 * kNsPerMs;
  c.pved.command_timeout_ns = 55 * kNsPerMs;  // off the 10 ms grid of the other frames
  ExpectSameRun(c, 3.0);
}

TEST(NodeServiceTest, EpsSteeringIsBitIdentical) {
  auto c = HilSine();
  c.system = SteeringSystem::kEps;
  c.load.kind = LoadKind::kNone;
  ExpectSameRun(c, 3.0);
}

}  // namespace
}  // namespace ehsteer::sim
