#include "ecu/pved_node.h"

#include <gtest/gtest.h>

#include "can/messages.h"
#include "can/virtual_bus.h"

namespace ehsteer::ecu {
namespace {

TEST(PvedNodeTest, FollowsTheCommandAndBlocksWhenCommandsStopFor300Ms) {
  can::VirtualBusParams bp;
  can::VirtualBus bus(bp);
  can::VirtualBusPort node_port(bus), ecu_port(bus);
  PvedNode pved(PvedNodeConfig{}, node_port);
  TimeNs now = 0;
  for (int i = 0; i < 100; ++i, now += kNsPerMs) {
    if (i % 10 == 0) ecu_port.Send(can::Encode(can::AuxValveCommandFromSetPoint(-125), 0x19), now);
    bus.AdvanceTo(now);
    pved.Tick(now);
  }
  EXPECT_FALSE(pved.blocked());
  EXPECT_NEAR(pved.spool_command(), -0.5, 1e-12);
  const TimeNs last = now - 10 * kNsPerMs;
  for (; now < last + 290 * kNsPerMs; now += kNsPerMs) {
    bus.AdvanceTo(now);
    pved.Tick(now);
  }
  EXPECT_FALSE(pved.blocked());
  for (; now < last + 320 * kNsPerMs; now += kNsPerMs) {
    bus.AdvanceTo(now);
    pved.Tick(now);
  }
  EXPECT_TRUE(pved.blocked());
  EXPECT_TRUE(pved.timed_out());
  EXPECT_EQ(pved.spool_command(), 0.0);
}

// The valve must be blocked at the plant within 300 ms of the last command's delivery: the
// actuator polls every millisecond, so it blocks at the last poll before the deadline.
TEST(PvedNodeTest, BlocksWithinTheTimeoutOfTheLastCommandNeverAPollLater) {
  can::VirtualBusParams bp;
  can::VirtualBus bus(bp);
  can::VirtualBusPort node_port(bus), ecu_port(bus);
  PvedNode pved(PvedNodeConfig{}, node_port);
  TimeNs now = 0;
  for (int i = 0; i < 100; ++i, now += kNsPerMs) {
    if (i % 10 == 0) ecu_port.Send(can::Encode(can::AuxValveCommandFromSetPoint(-125), 0x19), now);
    bus.AdvanceTo(now);
    pved.Tick(now);
  }
  const TimeNs last_sent = now - 10 * kNsPerMs;  // delivered a little later: the bound is safe
  TimeNs blocked_at = -1;
  for (; now < last_sent + 400 * kNsPerMs && blocked_at < 0; now += kNsPerMs) {
    bus.AdvanceTo(now);
    pved.Tick(now);
    if (pved.blocked()) blocked_at = now;
  }
  ASSERT_GT(blocked_at, 0);
  EXPECT_LE(blocked_at - last_sent, PvedNodeConfig{}.command_timeout_ns);
  EXPECT_GE(blocked_at - last_sent, PvedNodeConfig{}.command_timeout_ns - 2 * kNsPerMs);
}

TEST(PvedNodeTest, BlocksUntilTheFirstCommand) {
  can::VirtualBusParams bp;
  can::VirtualBus bus(bp);
  can::VirtualBusPort node_port(bus);
  PvedNode pved(PvedNodeConfig{}, node_port);
  pved.Tick(0);
  EXPECT_TRUE(pved.blocked());
}

}  // namespace
}  // namespace ehsteer::ecu
