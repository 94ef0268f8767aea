// The fault matrix of issue 10 as a test: every injected fault ends with the valve blocked
// within 300 ms (at the plant's valve input) and the expected reason; commands from senders
// without a claim are rejected; a latched fault clears only with the operator's off -> on.
#include "experiments/faults.h"

#include <cmath>

#include <gtest/gtest.h>
#include <unistd.h>
#include <string>

#include "can/frame_sink.h"
#include "can/j1939.h"
#include "can/messages.h"
#include "common/error.h"
#include "experiments/runner.h"
#include "experiments/scenario.h"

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

// Sees the steering ECU's Guidance Machine Status: any "non-recoverable fault" is a fault of the
// ECU (plausibility or other) in a run that has none injected.
class EcuFaultWatch final : public can::FrameSink {
 public:
  void OnFrame(const can::Frame& f, TimeNs t, int channel) override {
    if (channel != 1 || !f.extended || can::PgnOf(f.id) != can::kGuidanceMachineStatusPgn) return;
    const auto m = can::DecodeGuidanceMachineStatus(f);
    if (m && m.value.guidance_limit_status == can::GuidanceLimitStatus::kNonRecoverableFault && faults++ == 0) {
      first_s = ToSeconds(t);
    }
  }
  int faults = 0;
  double first_s = -1.0;
};

// The wheel-motion plausibility check is on by default; on the runs that made it false-trip
// before its redesign (the EHPV field paths: "wheel moves against the valve" at 3-4 deg) and the
// most loaded HIL sine, with every repetition, the ECU never faults.
TEST(FaultMatrix, ThePlausibilityCheckNeverFaultsOnTheEhpvFieldPathsAndTheLoadedHilSine) {
  for (const char* name : {"path-test1-ehpv", "path-test2-ehpv", "hil-sine-load-2300"}) {
    Scenario sc = LoadScenario(std::string(EHSTEER_SOURCE_DIR) + "/scenarios/thesis/" + name + ".toml");
    ASSERT_GT(sc.sim.ecu.plausibility_motion_deg, 0.0) << "the check is on by default";
    EcuFaultWatch watch;
    RunOptions opt;
    opt.frame_sinks.push_back(&watch);
    opt.out_dir = ::testing::TempDir() + "/plausibility-" + std::to_string(::getpid()) + "-" + name;
    opt.plots = false;
    const RunOutput out = RunScenario(sc, opt);
    EXPECT_EQ(watch.faults, 0) << name << ": the ECU faulted at " << watch.first_s << " s";
    EXPECT_NE(out.result.final_ecu_state, "fault") << name;
  }
}

}  // namespace
}  // namespace ehsteer::experiments
