#include "vehicle/gnss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::vehicle {
namespace {

/// The float error's lag-1 autocorrelation against exp(-dt / tau)
constexpr double kLag1CorrelationTol = 0.01;
/// The autocorrelation at one correlation time: a long lag, fewer independent samples
constexpr double kLongLagCorrelationTol = 0.15;
/// A fix through lat/lon and back to the local frame
constexpr double kGeodeticRoundTripTolM = 1e-6;
/// The heading drift of 20 deg/h over 10 s: the random walk adds about 0.002 deg of scatter
constexpr double kGyroDriftTolDeg = 0.01;

constexpr TimeNs kTickNs = kNsPerMs;  // the test steps the sensors at 1 kHz
constexpr double kStdRelTol = 0.08;   // 1000+ samples: std estimate good to a few percent
constexpr double kMeanTolM = 0.003;

LocalFrame TestFrame() { return LocalFrame(35.89, 128.61, 50.0); }

struct Collected {
  std::vector<GnssFix> fixes;
};

Collected RunReceiver(GnssReceiver& rx, const GnssInputs& in, TimeNs duration) {
  Collected c;
  for (TimeNs t = 0; t <= duration; t += kTickNs) {
    for (const GnssFix& f : rx.Step(in, t)) c.fixes.push_back(f);
  }
  return c;
}

double Std(const std::vector<GnssFix>& fixes, double truth, double Enu::*axis) {
  double sum_sq = 0.0;
  for (const GnssFix& f : fixes) sum_sq += (f.position.*axis - truth) * (f.position.*axis - truth);
  return std::sqrt(sum_sq / static_cast<double>(fixes.size()));
}

TEST(GnssReceiverTest, DeliversFixesAt5Hz) {
  GnssReceiver rx(GnssParams{}, TestFrame());
  const Collected c = RunReceiver(rx, {}, 10 * kNsPerS);
  // Measurements at 0, 0.2, ... 10.0 s; those after 9.95 s are still in the latency queue.
  ASSERT_EQ(c.fixes.size(), 50u);
  for (std::size_t i = 1; i < c.fixes.size(); ++i) {
    EXPECT_EQ(c.fixes[i].measured_at - c.fixes[i - 1].measured_at, 200 * kNsPerMs);
  }
}

TEST(GnssReceiverTest, DeliversEachFixAfterTheConfiguredLatency) {
  GnssParams p;
  p.latency_s = 0.35;  // longer than one period: two fixes in flight at once
  GnssReceiver rx(p, TestFrame());
  for (TimeNs t = 0; t <= 3 * kNsPerS; t += kTickNs) {
    for (const GnssFix& f : rx.Step({}, t)) {
      EXPECT_EQ(f.delivered_at - f.measured_at, 350 * kNsPerMs);
      EXPECT_EQ(t, f.delivered_at);  // delivered on the first tick it is due
    }
  }
}

TEST(GnssReceiverTest, RtkFixNoiseHasTheConfiguredStdWithASeed) {
  GnssParams p;
  p.seed = 11;
  GnssReceiver rx(p, TestFrame());
  const GnssInputs in{{10.0, -5.0, 2.6}, true};
  const Collected c = RunReceiver(rx, in, 400 * kNsPerS);
  ASSERT_GT(c.fixes.size(), 1900u);
  EXPECT_NEAR(Std(c.fixes, 10.0, &Enu::east_m), p.rtk_horizontal_std_m,
              kStdRelTol * p.rtk_horizontal_std_m);
  EXPECT_NEAR(Std(c.fixes, -5.0, &Enu::north_m), p.rtk_horizontal_std_m,
              kStdRelTol * p.rtk_horizontal_std_m);
  EXPECT_NEAR(Std(c.fixes, 2.6, &Enu::up_m), p.rtk_vertical_std_m,
              kStdRelTol * p.rtk_vertical_std_m);
  double mean_e = 0.0;
  for (const GnssFix& f : c.fixes) mean_e += f.position.east_m - 10.0;
  EXPECT_NEAR(mean_e / static_cast<double>(c.fixes.size()), 0.0, kMeanTolM);
  EXPECT_EQ(c.fixes.front().fix, FixType::kRtkFixed);
}

TEST(GnssReceiverTest, LosingRtkFixDegradesToFloatAccuracy) {
  GnssParams p;
  p.seed = 12;
  p.float_correlation_s = 1e-3;  // white, so 400 s of fixes give a tight std estimate
  GnssReceiver rx(p, TestFrame());
  const GnssInputs in{{0.0, 0.0, 0.0}, false};
  const Collected c = RunReceiver(rx, in, 400 * kNsPerS);
  EXPECT_NEAR(Std(c.fixes, 0.0, &Enu::east_m), p.float_horizontal_std_m,
              kStdRelTol * p.float_horizontal_std_m);
  EXPECT_EQ(c.fixes.back().fix, FixType::kRtkFloat);
  EXPECT_EQ(c.fixes.back().horizontal_std_m, p.float_horizontal_std_m);
}

TEST(GnssReceiverTest, FloatErrorWandersSlowlyWithItsCorrelationTime) {
  GnssParams p;
  p.seed = 13;
  p.float_correlation_s = 20.0;
  GnssReceiver rx(p, TestFrame());
  const Collected c = RunReceiver(rx, GnssInputs{{0.0, 0.0, 0.0}, false}, 2000 * kNsPerS);
  // Lag-one correlation of the east error: exp(-0.2 / 20) = 0.990; lag 100 (20 s): e^-1.
  auto corr = [&](std::size_t lag) {
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t i = 0; i + lag < c.fixes.size(); ++i) {
      sxy += c.fixes[i].position.east_m * c.fixes[i + lag].position.east_m;
      sxx += c.fixes[i].position.east_m * c.fixes[i].position.east_m;
    }
    return sxy / sxx;
  };
  EXPECT_NEAR(corr(1), std::exp(-0.2 / 20.0), kLag1CorrelationTol);
  EXPECT_NEAR(corr(100), std::exp(-1.0), kLongLagCorrelationTol);
}

TEST(GnssReceiverTest, GeodeticOutputMatchesTheEnuOutputThroughTheFrame) {
  const LocalFrame frame = TestFrame();
  GnssReceiver rx(GnssParams{}, frame);
  const Collected c = RunReceiver(rx, {{100.0, 200.0, 3.0}, true}, kNsPerS);
  ASSERT_FALSE(c.fixes.empty());
  const Enu back = frame.Forward(c.fixes.front().geodetic);
  EXPECT_NEAR(back.east_m, c.fixes.front().position.east_m, kGeodeticRoundTripTolM);
  EXPECT_NEAR(back.north_m, c.fixes.front().position.north_m, kGeodeticRoundTripTolM);
}

TEST(GnssReceiverTest, SameSeedGivesTheSameFixes) {
  GnssReceiver a(GnssParams{}, TestFrame());
  GnssReceiver b(GnssParams{}, TestFrame());
  const Collected ca = RunReceiver(a, {}, 2 * kNsPerS);
  const Collected cb = RunReceiver(b, {}, 2 * kNsPerS);
  ASSERT_EQ(ca.fixes.size(), cb.fixes.size());
  for (std::size_t i = 0; i < ca.fixes.size(); ++i) {
    EXPECT_EQ(ca.fixes[i].position.east_m, cb.fixes[i].position.east_m);
  }
}

TEST(GnssReceiverTest, RejectsALatencyLongerThanTheQueue) {
  GnssParams p;
  p.latency_s = 5.0;
  EXPECT_THROW(GnssReceiver(p, TestFrame()), ConfigError);
}

TEST(InsHeadingTest, SamplesAt100Hz) {
  InsHeading ins(InsParams{});
  int samples = 0;
  for (TimeNs t = 0; t < kNsPerS; t += kTickNs) samples += ins.Step({}, t) ? 1 : 0;
  EXPECT_EQ(samples, 100);
}

TEST(InsHeadingTest, HeadingDriftsAtTheGyroBias) {
  InsParams p;
  p.seed = 5;
  p.gnss_aiding_time_constant_s = 0.0;  // the free-running gyro
  InsHeading ins(p);
  const TimeNs duration = 600 * kNsPerS;  // 10 min: 20 deg/h gives 3.33 deg
  for (TimeNs t = 0; t <= duration; t += 10 * kNsPerMs) ins.Step({0.3, 0.0}, t);
  // ARW over 10 min: 0.0667 deg/sqrt(h) * sqrt(1/6 h) = 0.027 deg (1 sigma).
  constexpr double kDriftTolDeg = 0.15;
  EXPECT_NEAR(RadToDeg(ins.sample().heading_error_rad), 20.0 / 6.0, kDriftTolDeg);
  EXPECT_NEAR(RadToDeg(ins.sample().heading_rad - 0.3), 20.0 / 6.0, kDriftTolDeg);
  // Rate white noise per sample: ARW / sqrt(dt) = 40 deg/h (1 sigma); allow 6 sigma.
  constexpr double kRateTolDegH = 240.0;
  EXPECT_NEAR(RadToDeg(ins.sample().yaw_rate_rad_s) * 3600.0, 20.0, kRateTolDegH);
}

TEST(InsHeadingTest, AngleRandomWalkGrowsWithTheSquareRootOfTime) {
  InsParams p;
  p.gyro_bias_deg_h = 0.0;
  p.angle_random_walk_deg_rt_h = 6.0;  // exaggerated so a short run shows it
  p.gnss_aiding_time_constant_s = 0.0;
  constexpr int kRuns = 400;
  constexpr TimeNs kDuration = 100 * kNsPerS;
  double sum_sq = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    p.seed = static_cast<unsigned>(100 + run);
    InsHeading ins(p);
    for (TimeNs t = 0; t <= kDuration; t += 10 * kNsPerMs) ins.Step({}, t);
    const double e = RadToDeg(ins.sample().heading_error_rad);
    sum_sq += e * e;
  }
  const double expected_deg = 6.0 * std::sqrt(100.0 / 3600.0);
  constexpr double kArwRelTol = 0.12;
  EXPECT_NEAR(std::sqrt(sum_sq / kRuns), expected_deg, kArwRelTol * expected_deg);
}

TEST(InsHeadingTest, GnssAidingHoldsTheDriftAtBiasTimesTheTimeConstant) {
  InsParams p;
  p.seed = 6;
  p.gnss_aiding_time_constant_s = 10.0;
  InsHeading ins(p);
  for (TimeNs t = 0; t <= 600 * kNsPerS; t += 10 * kNsPerMs) ins.Step({0.3, 0.0}, t);
  // 20 deg/h x 10 s = 0.0556 deg (the ARW adds ~0.002 deg of scatter).
  EXPECT_NEAR(RadToDeg(ins.sample().heading_error_rad), 20.0 / 3600.0 * 10.0, kGyroDriftTolDeg);
}

TEST(InsHeadingTest, RejectsANonFiniteBias) {
  InsParams p;
  p.gyro_bias_deg_h = NAN;
  EXPECT_THROW(InsHeading{p}, ConfigError);
}

}  // namespace
}  // namespace ehsteer::vehicle
