#include "control/smith_controller.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/test/tolerances.h"
#include "control/steering_law.h"

namespace ehsteer::control {
namespace {

/// The closed loop on the model plant settles on the target within the transform's rounding
constexpr double kRegulatedAngleTolDeg = 0.05;

constexpr double kDt = 0.01;

SteeringControllerParams Smith() {
  SteeringControllerParams p;
  p.kind = ControllerKind::kSmith;
  p.static_friction = false;
  p.smith_ki_per_s2 = 0.0;
  p.smith_accel_feedforward = 0.0;
  return p;
}

SteeringControllerInputs Engaged(double target, double measured) { return {target, measured, true}; }

TEST(SmithControllerTest, RateModelIsTheInverseValveTransformReadForwards) {
  SmithController c(Smith());
  EXPECT_EQ(c.ModelRate(30.0), 0.0);  // inside the transform's dead band
  EXPECT_NEAR(c.ModelRate(32.569 * std::exp(0.0408 * 20.0)), 20.0, test::kClosedFormTol);
  EXPECT_NEAR(c.ModelRate(-32.569 * std::exp(0.0408 * 7.0)), -7.0, test::kClosedFormTol);
  EXPECT_NEAR(c.SetpointFor(-7.0), -32.569 * std::exp(0.0408 * 7.0), test::kClosedFormTol);
  EXPECT_EQ(c.SetpointFor(0.0), 0.0);
}

TEST(SmithControllerTest, FirstStepIsTheTransformOfKpTimesTheError) {
  const auto p = Smith();
  SmithController c(p);
  const auto out = c.Step(Engaged(1.0, 0.0), kDt);
  // Nothing in flight yet, target still: demand = Kp e.
  EXPECT_NEAR(out.predicted_deg, 0.0, test::kClosedFormTol);
  EXPECT_NEAR(out.error_deg, 1.0, test::kClosedFormTol);
  EXPECT_NEAR(out.setpoint, 32.569 * std::exp(0.0408 * p.smith_kp_per_s * 1.0), test::kClosedFormTol);
}

TEST(SmithControllerTest, PredictorAddsTheModelMotionOfTheLastDeadTime) {
  auto p = Smith();
  p.smith_spool_lag_s = 0.0;
  SmithController c(p);
  // A wheel that never moves: the prediction is the model's motion over the last
  // round(T_d / dt) = 17 set-points; once full, it stays the sum of 17 of them.
  double expected = 0.0;
  std::vector<double> rates;
  SteeringControllerOutputs out;
  for (int k = 0; k < 40; ++k) {
    out = c.Step(Engaged(2.0, 0.0), kDt);
    rates.push_back(c.ModelRate(out.setpoint));
  }
  const int n = static_cast<int>(std::lround(p.smith_dead_time_s / kDt));
  // The last step's prediction used the set-points of steps 39-n .. 38.
  for (int j = 39 - n; j <= 38; ++j) expected += rates[static_cast<std::size_t>(j)] * kDt;
  EXPECT_NEAR(out.predicted_deg, expected, test::kClosedFormTol);
}

TEST(SmithControllerTest, ADelayFreeLoopSeesNoOvershootOnAStep) {
  // Closed loop on the model itself (pure dead time + the transform's rate): with a matched
  // model the predicted error decays like the delay-free loop, so the wheel does not overshoot.
  auto p = Smith();
  p.smith_spool_lag_s = 0.0;
  SmithController c(p);
  const int n = static_cast<int>(std::lround(p.smith_dead_time_s / kDt));
  std::vector<double> sp(static_cast<std::size_t>(n) + 1, 0.0);
  double angle = 0.0, peak = 0.0;
  for (int k = 0; k < 400; ++k) {
    const auto out = c.Step(Engaged(5.0, angle), kDt);
    sp.push_back(out.setpoint);
    angle += c.ModelRate(sp[sp.size() - 1 - static_cast<std::size_t>(n)]) * kDt;
    peak = std::max(peak, angle);
  }
  EXPECT_NEAR(angle, 5.0, kRegulatedAngleTolDeg);
  EXPECT_LT(peak, 5.0 + 0.05);
}

TEST(SmithControllerTest, TargetIsPredictedOverTheDeadTimePlusTheRateFilter) {
  auto p = Smith();
  p.target_rate_filter_s = 0.0;
  SmithController c(p);
  SteeringControllerInputs in = Engaged(0.0, 0.0);
  in.target_rate_deg_s = 4.0;
  const auto out = c.Step(in, kDt);
  EXPECT_NEAR(out.target_rate_deg_s, 4.0, test::kClosedFormTol);
  EXPECT_NEAR(out.error_deg, (p.smith_dead_time_s) * 4.0, test::kClosedFormTol);
}

TEST(SmithControllerTest, IntegralDoesNotWindUpWhileTheSetpointSaturates) {
  auto p = Smith();
  p.smith_ki_per_s2 = 5.0;
  p.smith_dead_time_s = 0.0;
  SmithController c(p);
  for (int k = 0; k < 500; ++k) EXPECT_EQ(c.Step(Engaged(30.0, 0.0), kDt).setpoint, 250.0);
  // The wheel arrives: a wound-up integral (5 s x 5 x 30 deg) would keep it saturated; the
  // frozen one asks for at most the transform of its clamp.
  const auto out = c.Step(Engaged(30.0, 30.0), kDt);
  EXPECT_LE(std::fabs(out.setpoint), c.SetpointFor(p.smith_integral_limit_deg_s) + 1e-9);
}

TEST(SmithControllerTest, NonFiniteInputGivesZeroAndAFault) {
  SmithController c(Smith());
  const auto out = c.Step(Engaged(NAN, 0.0), kDt);
  EXPECT_EQ(out.setpoint, 0.0);
  EXPECT_EQ(out.status, ControllerStatus::kNonFiniteInput);
  EXPECT_EQ(c.Step({1.0, 0.0, false}, kDt).status, ControllerStatus::kDisengaged);
}

// A straight-line target with GNSS-like noise: the thesis rule re-arms on every sign change,
// the hysteresis does not (issue 12: count the impulses).
TEST(SmithControllerTest, HysteresisImpulseDoesNotChatterOnANoisyStraightTarget) {
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0.0, 0.3);
  SteeringControllerParams thesis;
  thesis.dead_time = false;
  SteeringControllerParams hyst = thesis;
  hyst.direction = DirectionDetection::kHysteresis;
  SteeringController a(thesis), b(hyst);
  double target = 0.0;
  for (int k = 0; k < 6000; ++k) {
    if (k % 10 == 0) target = noise(rng);  // a new fix every 0.1 s
    const double measured = 0.0;
    a.Step(Engaged(target, measured), kDt);
    b.Step(Engaged(target, measured), kDt);
  }
  const auto na = a.Step(Engaged(target, 0.0), kDt).impulses;
  const auto nb = b.Step(Engaged(target, 0.0), kDt).impulses;
  EXPECT_GT(na, 100u);
  EXPECT_LT(nb * 4, na);
}

TEST(SmithControllerTest, HysteresisStillFiresOnceAtEachReversalOfACleanSine) {
  SteeringControllerParams p;
  p.dead_time = false;
  p.direction = DirectionDetection::kHysteresis;
  SteeringController c(p);
  SteeringControllerOutputs out;
  for (int k = 0; k <= 1000; ++k) {  // 10 s of a 0.25 Hz sine: 5 reversals and the start
    const double t = k * kDt;
    out = c.Step(Engaged(5.0 * std::sin(2.0 * 3.14159265358979 * 0.25 * t), 0.0), kDt);
  }
  EXPECT_GE(out.impulses, 5u);
  EXPECT_LE(out.impulses, 6u);
}

TEST(SteeringLawTest, SelectsTheControllerByKind) {
  SteeringControllerParams p;
  p.static_friction = false;
  SteeringLaw thesis(p);
  SteeringController reference(p);
  EXPECT_EQ(thesis.Step(Engaged(1.0, 0.0), kDt).setpoint, reference.Step(Engaged(1.0, 0.0), kDt).setpoint);
  p.kind = ControllerKind::kSmith;
  SteeringLaw smith(p);
  SmithController s(p);
  EXPECT_EQ(smith.Step(Engaged(1.0, 0.0), kDt).setpoint, s.Step(Engaged(1.0, 0.0), kDt).setpoint);
  EXPECT_STREQ(ToString(smith.kind()), "smith");
}

}  // namespace
}  // namespace ehsteer::control
