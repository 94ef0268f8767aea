#include "ecu/pved_node.h"

#include <gtest/gtest.h>

#include "can/messages.h"
#include "can/virtual_bus.h"

namespace ehsteer::ecu {
namespace {

/// The PVED-CC on a virtual bus with an ECU port that sends valve commands; `now` advances by
/// the actuator's 1 ms poll.
struct PvedRig {
  can::VirtualBus bus{can::VirtualBusParams{}};
  can::VirtualBusPort node_port{bus}, ecu_port{bus};
  PvedNode pved{PvedNodeConfig{}, node_port};
  TimeNs now = 0;

  void Poll() {
    bus.AdvanceTo(now);
    pved.Tick(now);
  }
  /// 100 ms of commands at set-point -125 (spool -0.5) every 10 ms; returns when the last was sent.
  TimeNs CommandFor100Ms() {
    for (int i = 0; i < 100; ++i, now += kNsPerMs) {
      if (i % 10 == 0) ecu_port.Send(can::Encode(can::AuxValveCommandFromSetPoint(-125), 0x19), now);
      Poll();
    }
    return now - 10 * kNsPerMs;
  }
  /// Polls without commands until `until`.
  void SilentUntil(TimeNs until) {
    for (; now < until; now += kNsPerMs) Poll();
  }
};

constexpr double kExactSpool = 1e-12;  ///< -125 / 250 is exact in binary: only rounding

TEST(PvedNodeTest, FollowsTheCommandAndBlocksWhenCommandsStopFor300Ms) {
  PvedRig rig;
  const TimeNs last = rig.CommandFor100Ms();
  EXPECT_FALSE(rig.pved.blocked());
  EXPECT_NEAR(rig.pved.spool_command(), -0.5, kExactSpool);
  rig.SilentUntil(last + 290 * kNsPerMs);
  EXPECT_FALSE(rig.pved.blocked());
  rig.SilentUntil(last + 320 * kNsPerMs);
  EXPECT_TRUE(rig.pved.blocked());
  EXPECT_TRUE(rig.pved.timed_out());
  EXPECT_EQ(rig.pved.spool_command(), 0.0);
}

// The valve must be blocked at the plant within 300 ms of the last command's delivery: the
// actuator polls every millisecond, so it blocks at the last poll before the deadline.
TEST(PvedNodeTest, BlocksWithinTheTimeoutOfTheLastCommandNeverAPollLater) {
  PvedRig rig;
  const TimeNs last_sent = rig.CommandFor100Ms();  // delivered a little later: the bound is safe
  TimeNs blocked_at = -1;
  for (; rig.now < last_sent + 400 * kNsPerMs && blocked_at < 0; rig.now += kNsPerMs) {
    rig.Poll();
    if (rig.pved.blocked()) blocked_at = rig.now;
  }
  ASSERT_GT(blocked_at, 0);
  EXPECT_LE(blocked_at - last_sent, PvedNodeConfig{}.command_timeout_ns);
  EXPECT_GE(blocked_at - last_sent, PvedNodeConfig{}.command_timeout_ns - 2 * kNsPerMs);
}

TEST(PvedNodeTest, BlocksUntilTheFirstCommand) {
  PvedRig rig;
  rig.pved.Tick(0);
  EXPECT_TRUE(rig.pved.blocked());
}

}  // namespace
}  // namespace ehsteer::ecu
