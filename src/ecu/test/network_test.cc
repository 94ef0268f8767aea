#include "ecu/network.h"

#include <gtest/gtest.h>

#include "can/messages.h"

namespace ehsteer::ecu {
namespace {

TEST(NetworkTest, EveryMessageIdHasExactlyOneScheduleRow) {
  for (auto id : {MessageId::kTargetAngle, MessageId::kSteeredWheelAngle, MessageId::kAuxValveCommand,
                  MessageId::kAuxValveEstimatedFlow, MessageId::kGuidanceSystemCommand,
                  MessageId::kGuidanceMachineStatus, MessageId::kAddressClaimed, MessageId::kGnssPosition,
                  MessageId::kVesselHeading, MessageId::kSpeed, MessageId::kAttitude}) {
    int rows = 0;
    for (const auto& m : kNetworkSchedule) rows += m.id == id;
    EXPECT_EQ(rows, 1);
    EXPECT_EQ(Schedule(id).id, id);
  }
}

TEST(NetworkTest, ValveCommandsAreAtLeastTenMillisecondsApart) {
  EXPECT_GE(Schedule(MessageId::kAuxValveCommand).period_ns, 10 * kNsPerMs);
}

TEST(NetworkTest, TheGnssRowsAgreeWithTheDatabase) {
  EXPECT_EQ(Schedule(MessageId::kGnssPosition).period_ns, can::kGnssPositionPeriodNs);
  EXPECT_EQ(Schedule(MessageId::kGnssPosition).priority(), can::kGnssPositionPriority);
  EXPECT_EQ(Schedule(MessageId::kVesselHeading).period_ns, can::kVesselHeadingPeriodNs);
  EXPECT_EQ(Schedule(MessageId::kVesselHeading).priority(), can::kVesselHeadingPriority);
  EXPECT_EQ(Schedule(MessageId::kSpeed).priority(), can::kSpeedPriority);
  EXPECT_EQ(Schedule(MessageId::kAttitude).priority(), can::kAttitudePriority);
}

TEST(NetworkTest, EveryPeriodThatDiffersFromTheDatabaseSaysWhy) {
  for (const auto& m : kNetworkSchedule) {
    ASSERT_NE(m.spec, nullptr);
    if (m.period_ns != m.spec->database_period_ns) {
      EXPECT_FALSE(m.why_period.empty()) << m.name() << ": sent every " << m.period_ns
                                         << " ns, database " << m.spec->database_period_ns << " ns";
    }
  }
}

TEST(NetworkTest, TheValveCommandIsSentFasterThanTheDatabaseRecommendsAndSaysWhy) {
  const MessageSchedule& avc = Schedule(MessageId::kAuxValveCommand);
  EXPECT_EQ(avc.spec->database_period_ns, can::kAuxValveCommandPeriodNs);
  EXPECT_LT(avc.period_ns, avc.spec->database_period_ns);
  EXPECT_NE(avc.why_period.find("dead time"), std::string_view::npos);
}

}  // namespace
}  // namespace ehsteer::ecu
