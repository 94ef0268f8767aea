// The fault matrix of issue 10 as a test: every injected fault ends with the valve blocked
// within 300 ms (at the plant's valve input) and the expected reason; commands from senders
// without a claim are rejected; a latched fault clears only with the operator's off -> on.
#include "experiments/faults.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"

namespace ehsteer::experiments {
namespace {

TEST(FaultMatrix, EveryFaultBlocksTheValveWithin300MsWithTheExpectedReason) {
  const FaultMatrix m = RunFaultMatrix();
  ASSERT_GE(m.rows.size(), 25u);
  for (const auto& r : m.rows) {
    EXPECT_TRUE(r.pass) << r.id << ": " << r.fault << " -> " << r.observed << " (" << r.time_to_block_ms << " ms)";
    if (r.block_case) {
      EXPECT_LE(r.time_to_block_ms, 300.0) << r.id;
      EXPECT_NE(r.reason, "-") << r.id;
    }
  }
  EXPECT_EQ(m.passed(), static_cast<int>(m.rows.size()));
}

TEST(FaultMatrix, AnUnknownCaseIsAConfigErrorNamingIt) {
  try {
    RunFaultCase("no-such-case");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-case"), std::string::npos);
  }
}

}  // namespace
}  // namespace ehsteer::experiments
