#include "control/steering_controller.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/test/tolerances.h"

namespace ehsteer::control {
namespace {

/// A set-point of order 30..250 through the exponential transform against exp written out
constexpr double kTransformSetpointTol = 1e-6;

constexpr double kDt = 0.01;

SteeringControllerParams POnly() {
  SteeringControllerParams p;
  p.dead_time = false;
  p.dead_band = false;
  p.static_friction = false;
  return p;
}

// P plus the static-friction impulse, the target rate unfiltered so that the error is exact.
SteeringControllerParams StaticFrictionOnly() {
  auto p = POnly();
  p.static_friction = true;
  p.target_rate_filter_s = 0.0;
  return p;
}

SteeringControllerInputs Engaged(double target, double measured) {
  return {target, measured, true};
}

TEST(SteeringControllerTest, ProportionalTermScalesErrorSoThat250MeansFiftyDegPerSecond) {
  SteeringController c(POnly());
  const auto out = c.Step(Engaged(1.0, 0.0), kDt);
  EXPECT_NEAR(out.setpoint, 5.0 * POnly().kp_per_s * 1.0, test::kClosedFormTol);
}

TEST(SteeringControllerTest, DeadBandTransformLeavesTheDeadZoneAtOnce) {
  auto p = POnly();
  p.dead_band = true;
  SteeringController c(p);
  const auto out = c.Step(Engaged(0.5, 0.0), kDt);
  const double x = 5.0 * p.kp_per_s * 0.5;
  const double b = 0.0408 / 5.0;  // docs/system.md rounds this to 0.0082
  EXPECT_NEAR(out.setpoint, 32.569 * std::exp(b * x), kTransformSetpointTol);
  SteeringController d(p);
  EXPECT_NEAR(d.Step(Engaged(-0.5, 0.0), kDt).setpoint, -32.569 * std::exp(b * x), kTransformSetpointTol);
}

TEST(SteeringControllerTest, DeadTimeFeedforwardIsTauTimesTargetRate) {
  auto p = POnly();
  p.dead_time = true;
  p.tau_dt_s = 0.1;
  p.target_rate_filter_s = 0.0;
  SteeringController c(p);
  c.Step(Engaged(0.0, 0.0), kDt);
  const auto out = c.Step(Engaged(0.1, 0.1), kDt);  // 10 deg/s, no error
  EXPECT_NEAR(out.sp_dead_time, 5.0 * p.kp_per_s * 0.1 * 10.0, test::kClosedFormTol);
}

TEST(SteeringControllerTest, StaticFrictionImpulseFiresOnceOnReversalForItsDuration) {
  const auto p = StaticFrictionOnly();
  SteeringController c(p);
  double target = 0.0;
  int impulse_steps = 0;
  for (int i = 0; i < 100; ++i) {  // target moving up, measured lagging by 0.5 deg
    target += 0.05;
    if (c.Step(Engaged(target, target - 0.5), kDt).sp_static_friction != 0.0) ++impulse_steps;
  }
  EXPECT_EQ(impulse_steps, static_cast<int>(std::round(p.sf_duration_s / kDt)));
  int negative_steps = 0;
  for (int i = 0; i < 100; ++i) {  // reversal: target moving down, measured above
    target -= 0.05;
    const auto out = c.Step(Engaged(target, target + 0.5), kDt);
    if (out.sp_static_friction < 0.0) ++negative_steps;
    EXPECT_LE(out.sp_static_friction, 0.0);
  }
  EXPECT_EQ(negative_steps, static_cast<int>(std::round(p.sf_duration_s / kDt)));
}

TEST(SteeringControllerTest, NoImpulseWhileTheErrorIsBelowTheThreshold) {
  const auto p = StaticFrictionOnly();
  SteeringController c(p);
  double target = 0.0;
  for (int i = 0; i < 50; ++i) {
    target += 0.01;
    EXPECT_EQ(c.Step(Engaged(target, target - 0.1), kDt).sp_static_friction, 0.0);
  }
}

TEST(SteeringControllerTest, OutputSaturatesAt250) {
  SteeringController c(SteeringControllerParams{});
  EXPECT_EQ(c.Step(Engaged(30.0, 0.0), kDt).setpoint, 250.0);
  EXPECT_EQ(c.Step(Engaged(-30.0, 0.0), kDt).setpoint, -250.0);
}

TEST(SteeringControllerTest, NonFiniteInputGivesZeroAndAFault) {
  SteeringController c(SteeringControllerParams{});
  const auto out = c.Step(Engaged(std::nan(""), 0.0), kDt);
  EXPECT_EQ(out.setpoint, 0.0);
  EXPECT_EQ(out.status, ControllerStatus::kNonFiniteInput);
}

TEST(SteeringControllerTest, DisengagedGivesZero) {
  SteeringController c(SteeringControllerParams{});
  const auto out = c.Step({5.0, 0.0, false}, kDt);
  EXPECT_EQ(out.setpoint, 0.0);
  EXPECT_EQ(out.status, ControllerStatus::kDisengaged);
}

TEST(SteeringControllerTest, LowPassFilterSmoothsTheMeasuredAngle) {
  auto p = POnly();
  p.low_pass = LowPass::kMeasured;
  SteeringController c(p);
  c.Step(Engaged(0.0, 0.0), kDt);
  const auto out = c.Step(Engaged(0.0, 1.0), kDt);  // a 1 deg jump in the measurement
  const double alpha = kDt / (kDt + 1.0 / (2.0 * 3.14159265358979 * p.low_pass_cutoff_hz));
  EXPECT_NEAR(out.error_deg, -alpha, test::kClosedFormTol);
}

TEST(SteeringControllerTest, TargetPrefilterSmoothsTheTargetNotTheMeasurement) {
  auto p = POnly();
  p.low_pass = LowPass::kTarget;
  SteeringController c(p);
  c.Step(Engaged(0.0, 0.0), kDt);
  const double alpha = kDt / (kDt + 1.0 / (2.0 * 3.14159265358979 * p.low_pass_cutoff_hz));
  const auto target_jump = c.Step(Engaged(1.0, 0.0), kDt);  // a 1 deg jump in the target
  EXPECT_NEAR(target_jump.error_deg, alpha, test::kClosedFormTol);
  const auto measured_jump = c.Step(Engaged(1.0, 1.0), kDt);  // the measurement is not filtered
  EXPECT_NEAR(measured_jump.error_deg, alpha + (1.0 - alpha) * alpha - 1.0, test::kClosedFormTol);
}

TEST(SteeringControllerTest, LowPassIsOffByDefault) {
  SteeringController c(POnly());
  c.Step(Engaged(0.0, 0.0), kDt);
  EXPECT_NEAR(c.Step(Engaged(1.0, 0.0), kDt).error_deg, 1.0, test::kRoundOffTol);
}

}  // namespace
}  // namespace ehsteer::control
