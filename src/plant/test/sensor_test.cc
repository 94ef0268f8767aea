#include "plant/sensor.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/test/tolerances.h"
#include "plant/geometry.h"

namespace ehsteer::plant {
namespace {

/// The 30 deg end stop of the thesis's geometry, given to 0.01 deg
constexpr double kStopAngleTolDeg = 0.01;
/// The 2.147 mm per deg at the centre, given to three decimals
constexpr double kMmPerDegTol = 0.001;
/// The noise's sample standard deviation against its 0.05 deg: 10 %, the sampling error of kN samples
constexpr double kNoiseStdTolDeg = 0.005;

TEST(GeometryTest, StrokeToAngleIsAnArcSineOfTheArm) {
  SteeringGeometryParams g;
  EXPECT_NEAR(StrokeToAngleDeg(g, 0.0615), 30.0, kStopAngleTolDeg);
  EXPECT_NEAR(AngleToStrokeM(g, StrokeToAngleDeg(g, 0.02)), 0.02, test::kRoundOffTol);
  EXPECT_NEAR(1000.0 / AngleRateDegPerM(g, 0.0), 2.147, kMmPerDegTol);  // mm per deg at centre
}

TEST(SensorTest, QuantisesToTheAdcStepAndHoldsBetweenSamples) {
  WheelAngleSensorParams p;
  p.noise_std_deg = 0.0;
  SteeringGeometryParams g;
  WheelAngleSensor s(p, g);
  EXPECT_TRUE(s.Step(0.01, 0));
  const double q = p.span_m / (std::ldexp(1.0, p.adc_bits) - 1.0);
  const double xq = std::round((0.01 + 0.15) / q) * q - 0.15;
  EXPECT_NEAR(s.measured_deg(), StrokeToAngleDeg(g, xq), test::kRoundOffTol);
  EXPECT_FALSE(s.Step(0.02, FromSeconds(0.005)));  // held
  EXPECT_TRUE(s.Step(0.02, FromSeconds(0.010)));
}

TEST(SensorTest, NoiseIsSeededAndHasTheConfiguredSpread) {
  WheelAngleSensorParams p;
  p.noise_std_deg = 0.05;
  p.adc_bits = 24;
  SteeringGeometryParams g;
  WheelAngleSensor a(p, g), b(p, g);
  double sum2 = 0.0;
  constexpr int kN = 4000;
  for (int i = 0; i < kN; ++i) {
    const TimeNs t = i * FromSeconds(p.sample_period_s);
    a.Step(0.0, t);
    b.Step(0.0, t);
    EXPECT_EQ(a.measured_deg(), b.measured_deg());
    sum2 += a.measured_deg() * a.measured_deg();
  }
  EXPECT_NEAR(std::sqrt(sum2 / kN), 0.05, kNoiseStdTolDeg);
}

}  // namespace
}  // namespace ehsteer::plant
