#include "vehicle/tractor.h"

#include <gtest/gtest.h>

#include "common/test/tolerances.h"

#include <cmath>
#include <vector>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::vehicle {
namespace {

/// The load table interpolated half-way between two of its points
constexpr double kTableTolN = 1e-6;

constexpr double kPositionTolM = 1e-9;
constexpr double kSmallStepTolM = 1e-6;
constexpr double kLoadTolN = 1e-9;

TEST(TractorTest, DrivesAStraightLineAlongItsHeading) {
  TractorState start;
  start.yaw_rad = DegToRad(30.0);
  Tractor tractor(TractorParams{}, start);
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(tractor.Step({2.0, 0.0}, 0.1));
  EXPECT_NEAR(tractor.state().x_m, 20.0 * std::cos(DegToRad(30.0)), kPositionTolM);
  EXPECT_NEAR(tractor.state().y_m, 20.0 * std::sin(DegToRad(30.0)), kPositionTolM);
  EXPECT_NEAR(tractor.state().yaw_rad, DegToRad(30.0), test::kRoundOffTol);
}

TEST(TractorTest, ConstantSteerDrivesACircleOfRadiusLOverTanDeltaThatClosesOnItself) {
  const TractorParams p;
  const double delta = DegToRad(20.0);
  const double radius = p.wheelbase_m / std::tan(delta);
  const double v = 1.5;
  const double period_s = 2.0 * kPi * radius / v;
  const int steps = 1000;
  Tractor tractor(p);
  EXPECT_NEAR(tractor.TurningRadius(delta), radius, test::kRoundOffTol);
  double max_dist_err = 0.0;
  for (int i = 0; i < steps; ++i) {
    ASSERT_TRUE(tractor.Step({v, delta}, period_s / steps));
    // Left turn from the origin heading east: the centre is at (0, R).
    const double d = std::hypot(tractor.state().x_m, tractor.state().y_m - radius);
    max_dist_err = std::max(max_dist_err, std::fabs(d - radius));
  }
  EXPECT_LT(max_dist_err, kPositionTolM);
  EXPECT_NEAR(tractor.state().x_m, 0.0, kPositionTolM);
  EXPECT_NEAR(tractor.state().y_m, 0.0, kPositionTolM);
  EXPECT_NEAR(tractor.state().yaw_rad, 0.0, test::kClosedFormTol);
}

TEST(TractorTest, OneLongStepEqualsManySmallSteps) {
  const TractorInputs in{1.8, DegToRad(-12.0)};
  Tractor one(TractorParams{});
  Tractor many(TractorParams{});
  ASSERT_TRUE(one.Step(in, 5.0));
  for (int i = 0; i < 5000; ++i) ASSERT_TRUE(many.Step(in, 0.001));
  EXPECT_NEAR(one.state().x_m, many.state().x_m, kSmallStepTolM);
  EXPECT_NEAR(one.state().y_m, many.state().y_m, kSmallStepTolM);
  EXPECT_NEAR(one.state().yaw_rad, many.state().yaw_rad, test::kClosedFormTol);
}

TEST(TractorTest, SteerIsClampedToTheMechanicalLimit) {
  TractorParams p;
  Tractor clamped(p);
  Tractor at_limit(p);
  clamped.Step({1.0, 1.3}, 1.0);
  at_limit.Step({1.0, p.max_steer_rad}, 1.0);
  EXPECT_DOUBLE_EQ(clamped.state().yaw_rad, at_limit.state().yaw_rad);
}

TEST(TractorTest, NonFiniteInputHoldsTheState) {
  Tractor tractor(TractorParams{});
  EXPECT_FALSE(tractor.Step({NAN, 0.0}, 0.01));
  EXPECT_FALSE(tractor.Step({1.0, INFINITY}, 0.01));
  EXPECT_FALSE(tractor.Step({1.0, 0.0}, 0.0));
  EXPECT_EQ(tractor.state().x_m, 0.0);
}

TEST(TractorTest, AntennaSitsAheadOfTheRearAxleAlongTheHeading) {
  TractorState start;
  start.x_m = 3.0;
  start.yaw_rad = kPi / 2.0;
  Tractor tractor(TractorParams{}, start);
  const Position3 a = tractor.AntennaPosition();
  EXPECT_NEAR(a.x_m, 3.0, test::kRoundOffTol);
  EXPECT_NEAR(a.y_m, TractorParams{}.antenna_forward_m, test::kRoundOffTol);
  EXPECT_EQ(a.z_m, TractorParams{}.antenna_height_m);
}

TEST(TractorTest, LateralSlipHasTheConfiguredStationaryStatisticsWithASeed) {
  TractorParams p;
  p.disturbances = true;
  p.seed = 42;
  Tractor tractor(p);
  const double dt = 0.01;
  const int n = 400'000;  // 4000 s = 2000 correlation times
  double sum = 0.0;
  double sum_sq = 0.0;
  double lag_sum = 0.0;
  const int lag = static_cast<int>(p.lateral_slip_correlation_s / dt);
  std::vector<double> history(static_cast<std::size_t>(lag), 0.0);
  for (int i = 0; i < n; ++i) {
    tractor.Step({2.0 / 3.6, 0.0}, dt);
    const double u = tractor.state().lateral_slip_m_s;
    sum += u;
    sum_sq += u * u;
    const std::size_t k = static_cast<std::size_t>(i % lag);
    if (i >= lag) lag_sum += u * history[k];
    history[k] = u;
  }
  const double mean = sum / n;
  const double var = sum_sq / n - mean * mean;
  constexpr double kStdRelTol = 0.1;
  constexpr double kMeanTolMPerS = 0.003;
  constexpr double kCorrTol = 0.1;
  EXPECT_NEAR(mean, 0.0, kMeanTolMPerS);
  EXPECT_NEAR(std::sqrt(var), p.lateral_slip_std_m_s, kStdRelTol * p.lateral_slip_std_m_s);
  // Autocorrelation at one correlation time is exp(-1).
  EXPECT_NEAR(lag_sum / (n - lag) / var, std::exp(-1.0), kCorrTol);
}

TEST(TractorTest, DisturbancesAreReproducibleForASeedAndDifferForAnother) {
  TractorParams p;
  p.disturbances = true;
  p.seed = 7;
  Tractor a(p);
  Tractor b(p);
  p.seed = 8;
  Tractor c(p);
  for (int i = 0; i < 1000; ++i) {
    a.Step({1.0, 0.1}, 0.01);
    b.Step({1.0, 0.1}, 0.01);
    c.Step({1.0, 0.1}, 0.01);
  }
  EXPECT_EQ(a.state().x_m, b.state().x_m);
  EXPECT_EQ(a.state().yaw_rad, b.state().yaw_rad);
  EXPECT_NE(a.state().y_m, c.state().y_m);
}

TEST(TractorTest, RejectsANonPositiveWheelbase) {
  TractorParams p;
  p.wheelbase_m = 0.0;
  EXPECT_THROW(Tractor{p}, ConfigError);
}

TEST(SteeringLoadTest, MatchesTheFieldMeasurementsAtTheMeasuredSpeeds) {
  EXPECT_NEAR(SteeringLoadFromSpeed(0.0), 9380.0, kLoadTolN);
  EXPECT_NEAR(SteeringLoadFromSpeed(1.0 / 3.6), 1548.0, kLoadTolN);
  EXPECT_NEAR(SteeringLoadFromSpeed(3.0 / 3.6), 1165.0, kLoadTolN);
}

TEST(SteeringLoadTest, IsLinearBetweenPointsHeldAbove3KmhAndSymmetricInReverse) {
  EXPECT_NEAR(SteeringLoadFromSpeed(2.0 / 3.6), 0.5 * (1548.0 + 1165.0), kTableTolN);
  EXPECT_NEAR(SteeringLoadFromSpeed(5.5 / 3.6), 1165.0, kLoadTolN);
  EXPECT_NEAR(SteeringLoadFromSpeed(-1.0 / 3.6), 1548.0, kLoadTolN);
  EXPECT_GT(SteeringLoadFromSpeed(20.0), kFrontAxleRaisedLoadN);
}

}  // namespace
}  // namespace ehsteer::vehicle
