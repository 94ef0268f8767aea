#include "ecu/realtime_loop.h"

#include <atomic>
#include <vector>

#include <gtest/gtest.h>

namespace ehsteer::ecu {
namespace {

TEST(LatenessHistogramTest, CountsIntoBucketsAndKeepsTheMaximum) {
  LatenessHistogram h;
  h.Add(10 * kNsPerUs);
  h.Add(150 * kNsPerUs);
  h.Add(2 * kNsPerMs);
  EXPECT_EQ(h.counts[0], 1u);
  EXPECT_EQ(h.counts[2], 1u);
  EXPECT_EQ(h.counts[5], 1u);
  EXPECT_EQ(h.max_ns, 2 * kNsPerMs);
  EXPECT_EQ(h.Over(kNsPerMs), 1u);
  EXPECT_EQ(h.total, 3u);
}

// Checks the schedule, not the machine's speed: deadlines are start + k * period exactly.
TEST(RealTimeLoopTest, DeadlinesAreAbsoluteSoTheScheduleDoesNotDrift) {
  RealTimeLoop loop(kNsPerMs);
  TimeNs last = 0;
  for (int k = 1; k <= 20; ++k) {
    last = loop.WaitNext();
    EXPECT_EQ(last, loop.start_ns() + k * kNsPerMs);
  }
  EXPECT_GE(MonotonicNs(), last);
  EXPECT_EQ(loop.lateness().total, 20u);
}

// The processes' loop: whole periods since the start, ends at the duration or on the stop flag.
TEST(ProcessLoopTest, CountsWholePeriodsAndEndsAtTheDurationOrTheStopFlag) {
  std::atomic<bool> stop{false};
  ProcessLoop loop(kNsPerMs, 5 * kNsPerMs, stop, /*tick_at_start=*/false);
  std::vector<TimeNs> ticks;
  TimeNs t = 0;
  while (loop.Next(t)) ticks.push_back(t);
  EXPECT_EQ(ticks, (std::vector<TimeNs>{1 * kNsPerMs, 2 * kNsPerMs, 3 * kNsPerMs, 4 * kNsPerMs}));
  EXPECT_EQ(t, 5 * kNsPerMs);  // how far the run got

  ProcessLoop plant(kNsPerMs, 0, stop, /*tick_at_start=*/true);
  ASSERT_TRUE(plant.Next(t));
  EXPECT_EQ(t, 0);
  EXPECT_TRUE(plant.LogDue(t));  // logs at 0, 10 ms, ...
  ASSERT_TRUE(plant.Next(t));
  EXPECT_EQ(t, kNsPerMs);
  EXPECT_FALSE(plant.LogDue(t));
  EXPECT_FALSE(plant.StatusDue(t));  // status from 1 s on
  EXPECT_TRUE(plant.StatusDue(kNsPerS));
  EXPECT_FALSE(plant.StatusDue(kNsPerS + kNsPerMs));
  EXPECT_TRUE(plant.LogDue(10 * kNsPerMs));
  stop = true;
  EXPECT_FALSE(plant.Next(t));
  EXPECT_NE(plant.ScheduleReport().find("periods more than 1 ms late: "), std::string::npos);
}

}  // namespace
}  // namespace ehsteer::ecu
