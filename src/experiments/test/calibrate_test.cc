// `ehsteer calibrate` on the twin in process (experiments/calibrate.h): the Calibrator node over
// virtual buses against the HIL rig without its ECU. What is checked against what:
//   dead band         - the twin's own spool overlap, ehpv.overlap_frac x 250 (a parameter);
//   transform a, b    - the twin's open-loop identification IdentifyValve (the thesis's procedure
//                       on the plant alone, no bus, no node): the same physics measured another way;
//   maximum rate      - IdentifyValve's rate at set-point 250;
//   dead time         - IdentifyDeadTime (sine-lag) in process with the calibrated transform;
//   impulse           - only that a pulse broke away (no twin parameter states it);
//   safety            - aborts with the named option, valve commands "block" after an abort.
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "can/j1939.h"
#include "can/messages.h"
#include "can/virtual_bus.h"
#include "experiments/calibrate.h"
#include "experiments/identify.h"
#include "experiments/runner.h"
#include "experiments/scenario.h"
#include "sim/hil_simulation.h"

namespace ehsteer::experiments {
namespace {

/// The calibration in process against the offline identification of the same valve: 2 % (the node sees the bus, the PVED-CC and the 10 ms command grid)
constexpr double kSameRuleRelTol = 0.02;
/// Tau_DT by the same rule in process and offline: 3 control periods (the node's loop runs on the bus, the ECU's on its own target frames)
constexpr double kDeadTimeTolS = 0.03;
/// A value written to the calibration TOML and read back: the digits the TOML keeps
constexpr double kTomlRelTol = 1e-4;
/// Tau_DT written to the TOML and read back, s
constexpr double kTomlTauTolS = 1e-5;
/// The static-friction impulse written to the TOML and read back
constexpr double kTomlImpulseTol = 1e-6;

Scenario HilSine() {
  return LoadScenario(std::string(EHSTEER_SOURCE_DIR) + "/scenarios/thesis/hil-sine-p-dt-db-sf.toml");
}

const CalibrationResult& Nominal() {
  static const CalibrationResult r = CalibrateOnTwin(HilSine(), TwinCalibrationOptions{});
  return r;
}

TEST(CalibrateOnTwin, CompletesAndFindsTheTwinsOwnParameters) {
  const Scenario sc = HilSine();
  const auto& r = Nominal();
  ASSERT_TRUE(r.completed) << r.abort_reason;
  // Dead band: the spool overlap is 35 set-point units; a held set-point must also open the
  // first metering step (0.15 of stroke = 37.5) far enough to move 0.2 deg within 1 s.
  const double overlap = sc.sim.plant.ehpv.overlap_frac * 250.0;
  for (const auto* d : {&r.left, &r.right}) {
    ASSERT_TRUE(d->dead_band_setpoint.has_value());
    EXPECT_GE(*d->dead_band_setpoint, overlap);
    EXPECT_LE(*d->dead_band_setpoint, overlap + 4.0);
    ASSERT_TRUE(d->breakaway_pulse.has_value());
    EXPECT_GT(*d->breakaway_pulse, *d->dead_band_setpoint);
  }
  // Transform: within 2 % of the open-loop identification (both are the thesis's rule; this
  // one sees the bus, the PVED-CC node and the 10 ms command grid).
  const auto ref = IdentifyValve(sc.sim, sc.sim.pump_flow_lpm);
  EXPECT_NEAR(r.fit.a, ref.fit.a, kSameRuleRelTol * ref.fit.a);
  EXPECT_NEAR(r.fit.b_per_deg_s, ref.fit.b_per_deg_s, kSameRuleRelTol * ref.fit.b_per_deg_s);
  EXPECT_GT(r.fit.r2, 0.99);
  // Both directions: the twin's double-rod cylinder and metering are symmetric, so the left and
  // right gains must agree within 2 % (an asymmetric valve would show here).
  EXPECT_NEAR(r.left.fit.b_per_deg_s, r.right.fit.b_per_deg_s, kSameRuleRelTol * r.left.fit.b_per_deg_s);
  ASSERT_TRUE(ref.points.back().rate_deg_s.has_value());
  EXPECT_NEAR(r.max_rate_deg_s, *ref.points.back().rate_deg_s, kSameRuleRelTol * *ref.points.back().rate_deg_s);
  // Dead time: the same rule in process, on the calibrated transform, within 0.03 s (3 control
  // periods: the node's loop runs on the bus, the ECU's on its own target frames).
  ASSERT_TRUE(r.tau_dt_s.has_value());
  sim::SimConfig c = sc.sim;
  c.ecu.controller = CalibratedController(r);
  const double tau = IdentifyDeadTime(c, DeadTimeMethod::kSineLag);
  EXPECT_NEAR(*r.tau_dt_s, tau, kDeadTimeTolS);
}

TEST(CalibrateOnTwin, ConfigTomlLoadsAsAScenarioWithTheIdentifiedValues) {
  const auto& r = Nominal();
  ASSERT_TRUE(r.completed);
  const Scenario s = ParseScenario(ControllerConfigToml(r, "test"), "calibration.toml");
  EXPECT_TRUE(s.tau_dt_given);
  const auto& k = s.sim.ecu.controller;
  EXPECT_NEAR(k.transform_a, r.fit.a, kTomlRelTol * r.fit.a);
  EXPECT_NEAR(k.transform_b_per_deg_s, r.fit.b_per_deg_s, kTomlRelTol * r.fit.b_per_deg_s);
  EXPECT_NEAR(k.tau_dt_s, *r.tau_dt_s, kTomlTauTolS);
  EXPECT_NEAR(k.sf_impulse, r.sf_impulse, kTomlImpulseTol);
  EXPECT_NEAR(k.max_rate_deg_s, r.max_rate_deg_s, kTomlRelTol * r.max_rate_deg_s);
}

// A regression guard, not evidence of optimality: on this twin the calibrated controller must
// steer the HIL sine at least as well as the thesis's hand-set parameters (the claim).
TEST(CalibrateOnTwin, CalibratedControllerSteersTheHilSineAtLeastAsWellAsHandSet) {
  const auto& r = Nominal();
  ASSERT_TRUE(r.completed);
  RunOptions ro;
  ro.plots = false;
  ro.out_dir = (std::filesystem::path(testing::TempDir()) / ("calibrate-" + std::to_string(::getpid()))).string();
  Scenario hand = HilSine();
  Scenario cal = HilSine();
  ApplySettings(cal, ControllerSettings(r));
  const double rms_hand = RunScenario(hand, ro).doc["metrics"]["rms_angle_error_deg"].get<double>();
  const double rms_cal = RunScenario(cal, ro).doc["metrics"]["rms_angle_error_deg"].get<double>();
  std::filesystem::remove_all(ro.out_dir);
  EXPECT_LE(rms_cal, rms_hand) << "hand-set " << rms_hand << " calibrated " << rms_cal;
}

TEST(CalibrateOnTwin, StartOutsideTheLimitsAbortsNamingTheOption) {
  TwinCalibrationOptions o;
  o.calibration.centre_deg = 10.0;
  o.calibration.limit_deg = 8.0;
  o.calibration.start_deg = 6.0;
  o.calibration.window_deg = 3.0;
  const auto r = CalibrateOnTwin(HilSine(), o);
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.abort_reason.find("--limit"), std::string::npos) << r.abort_reason;
}

TEST(CalibrationOptions, BadValuesNameTheOption) {
  CalibrationOptions o;
  o.limit_deg = 100.0;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--limit"), std::string::npos) << e.what();
  }
  CalibrationOptions p;
  p.setpoints = {50.0, 300.0, 100.0};
  EXPECT_THROW(p.Validate(), ConfigError);
}

// A fake channel 2: the calibrator's node and a sensor whose angle is given as a function of time
// (nullopt: silent). Runs 4 s; counts the valve commands after the node finished.
struct FakeRun {
  CalibratorState state;
  std::string reason;
  int commands_after_end = 0;
  int open_after_end = 0;
  CalibrationResult result;
};
template <class AngleAt>
FakeRun RunAgainstFakeSensor(AngleAt angle_at) {
  can::VirtualBus bus1(sim::ChannelParams(1));
  can::VirtualBus bus2(sim::ChannelParams(2));
  can::VirtualBusPort node1(bus1), node2(bus2), sensor(bus2);
  Calibrator cal(CalibrationOptions{}, ecu::SteeringEcuConfig{}, node1, node2);
  FakeRun run;
  bool confirmed = false;
  for (TimeNs t = 0; t < 4 * kNsPerS; t += kNsPerMs) {
    bus1.AdvanceTo(t);
    bus2.AdvanceTo(t);
    const std::optional<double> a = angle_at(ToSeconds(t));
    if (a && t % (10 * kNsPerMs) == 0) {
      can::SteeredWheelAngle msg;
      msg.wheel_angle_deg = *a;
      sensor.Send(can::Encode(msg), t);
    }
    can::Frame f;
    TimeNs ts = 0;
    while (sensor.Receive(f, ts)) {
      if (!f.extended || can::PgnOf(f.id) != can::kAuxValveCommandPgnBase) continue;
      const auto d = can::DecodeAuxValveCommand(f);
      if (!d) continue;
      if (cal.finished()) {
        ++run.commands_after_end;
        if (d.value.state != can::ValveState::kBlock || can::SetPointOf(d.value) != 0) ++run.open_after_end;
      }
    }
    cal.Tick(t);
    if (!confirmed && cal.state() == CalibratorState::kReady) {
      confirmed = true;
      cal.Confirm(t);
    }
  }
  run.state = cal.state();
  run.reason = cal.result().abort_reason;
  run.result = cal.result();
  return run;
}

// The wheel angle's gaps while it steers: every 10 ms on the twin; a sensor that pauses for 60 ms
// (under the 0.2 s --wheel-timeout, so the run goes on) makes the result suspect.
TEST(Calibrator, ReportsTheLongestWheelAngleGapAndFlagsAPause) {
  const auto& twin = Nominal();
  EXPECT_GT(twin.angle_frames, 1000U);
  EXPECT_NEAR(twin.max_angle_gap_s, 0.010, 0.0015);  // the sensor's 10 ms, +- the node's 1 ms loop
  EXPECT_FALSE(twin.AngleGapSuspect());
  const auto steady = RunAgainstFakeSensor([](double) { return std::optional<double>(0.0); });
  EXPECT_NEAR(steady.result.max_angle_gap_s, 0.010, 0.0015);
  EXPECT_FALSE(steady.result.AngleGapSuspect());
  const auto paused = RunAgainstFakeSensor([](double t) {
    return t >= 2.0 && t < 2.05 ? std::nullopt : std::optional<double>(0.0);
  });
  EXPECT_EQ(paused.state, CalibratorState::kRunning) << paused.reason;
  EXPECT_NEAR(paused.result.max_angle_gap_s, 0.060, 0.0015);
  EXPECT_TRUE(paused.result.AngleGapSuspect());
}

TEST(Calibrator, WheelAngleTimeoutAbortsAndBlocksTheValve) {
  const auto r = RunAgainstFakeSensor([](double t) { return t < 2.0 ? std::optional<double>(0.0) : std::nullopt; });
  EXPECT_EQ(r.state, CalibratorState::kAborted);
  EXPECT_NE(r.reason.find("no wheel angle"), std::string::npos) << r.reason;
  EXPECT_GT(r.commands_after_end, 100);
  EXPECT_EQ(r.open_after_end, 0);
}

// The driver turns the wheel (1 deg/s to the right from 1.5 s): whatever the probe, the motion is
// not the valve's (against a left command, or on after the block), so the node aborts.
TEST(Calibrator, SteeringWheelInputAbortsAndBlocksTheValve) {
  const auto r = RunAgainstFakeSensor(
      [](double t) { return std::optional<double>(t < 1.5 ? 0.0 : -1.0 * (t - 1.5)); });
  EXPECT_EQ(r.state, CalibratorState::kAborted);
  EXPECT_NE(r.reason.find("steering-wheel input"), std::string::npos) << r.reason;
  EXPECT_GT(r.commands_after_end, 50);
  EXPECT_EQ(r.open_after_end, 0);
}

}  // namespace
}  // namespace ehsteer::experiments
