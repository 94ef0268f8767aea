#include "guidance/delay_compensated.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/test/counting_allocator.h"
#include "common/test/tolerances.h"
#include "guidance/path.h"
#include "guidance/test/bicycle_sim.h"

namespace ehsteer::guidance {
namespace {

/// The crab angle from a window of chords on an arc
constexpr double kCrabTolRad = 1e-3;

using testing::BicycleState;
using testing::BicycleStep;

constexpr double kL = 2.2;

Path Line(double length_m) {
  Path p;
  p.AddLine(0.0, 0.0, length_m, 0.0);
  return p;
}

TEST(DelayCompensatedTest, ArcStepIsTheExactBicycleForAHeldSteer) {
  const Pose2 p0{1.0, -2.0, 0.3};
  for (double steer : {0.0, 0.2, -0.45}) {
    BicycleState s{p0.x_m, p0.y_m, p0.yaw_rad};
    for (int i = 0; i < 1000; ++i) s = BicycleStep(s, 2.0, steer, kL, 1e-3);  // 2 m
    const Pose2 q = ArcStep(p0, steer, kL, 2.0);
    EXPECT_NEAR(q.x_m, s.x_m, test::kClosedFormTol) << steer;
    EXPECT_NEAR(q.y_m, s.y_m, test::kClosedFormTol) << steer;
    EXPECT_NEAR(q.yaw_rad, s.yaw_rad, test::kRoundOffTol) << steer;
  }
}

TEST(DelayCompensatedTest, HistoryReturnsTheCommandInForceAndWraps) {
  SteerHistory h;
  EXPECT_EQ(h.At(5.0), 0.0);
  h.Push(1.0, 0.1);
  h.Push(1.1, 0.2);
  EXPECT_EQ(h.At(0.99), 0.0);
  EXPECT_EQ(h.At(1.0), 0.1);
  EXPECT_EQ(h.At(1.05), 0.1);
  EXPECT_EQ(h.At(7.0), 0.2);
  for (int i = 0; i < 200; ++i) h.Push(2.0 + 0.1 * i, 0.001 * i);
  EXPECT_EQ(h.size(), SteerHistory::kHistoryCapacity);
  EXPECT_DOUBLE_EQ(h.TimeAt(h.size() - 1), 2.0 + 0.1 * 199);
  EXPECT_DOUBLE_EQ(h.At(2.0 + 0.1 * 150 + 0.05), 0.001 * 150);
  h.Push(0.5, 0.3);  // a restarted clock
  EXPECT_EQ(h.size(), 1u);
  EXPECT_EQ(h.At(0.6), 0.3);
}

TEST(DelayCompensatedTest, PredictionFollowsTheCommandsSentOverTheHorizon) {
  const Pose2 now{0.0, 0.0, 0.0};
  SteerHistory h;
  EXPECT_EQ(PredictPose(now, 2.0, kL, h, 10.0, 0.0).x_m, 0.0);  // no horizon: unchanged
  // Nothing sent: straight ahead v tau.
  Pose2 p = PredictPose(now, 2.0, kL, h, 10.0, 0.5);
  EXPECT_NEAR(p.x_m, 1.0, test::kClosedFormTol);
  EXPECT_NEAR(p.y_m, 0.0, test::kClosedFormTol);
  // 0.1 rad sent at 9.7 s, -0.05 rad at 9.9 s; horizon 0.5 s: 0 for 0.2 s, 0.1 for 0.2 s, -0.05 for 0.1 s.
  h.Push(9.0, 0.0);
  h.Push(9.7, 0.1);
  h.Push(9.9, -0.05);
  p = PredictPose(now, 2.0, kL, h, 10.0, 0.5);
  Pose2 e = ArcStep(now, 0.0, kL, 0.4);
  e = ArcStep(e, 0.1, kL, 0.4);
  e = ArcStep(e, -0.05, kL, 0.2);
  EXPECT_NEAR(p.x_m, e.x_m, test::kClosedFormTol);
  EXPECT_NEAR(p.y_m, e.y_m, test::kClosedFormTol);
  EXPECT_NEAR(p.yaw_rad, e.yaw_rad, test::kClosedFormTol);
  // A command sent before the horizon's start is the one in force at its start.
  p = PredictPose(now, 2.0, kL, h, 10.0, 0.05);
  e = ArcStep(now, -0.05, kL, 0.1);
  EXPECT_NEAR(p.y_m, e.y_m, test::kClosedFormTol);
}

TEST(DelayCompensatedTest, TheScheduleCapsTheTimeBandwidthAndKeepsTheDamping) {
  DelayCompensatedParams p;
  p.chained.kp_per_m2 = 0.36;
  p.chained.kd_per_m = 0.84;  // w = 0.6, zeta = 0.7
  Gains g = ScheduledGains(p, 3.0);
  EXPECT_DOUBLE_EQ(g.kp_per_m2, 0.36);  // no schedule
  p.max_bandwidth_rad_per_s = 0.9;
  g = ScheduledGains(p, 1.0);  // w v = 0.6 < 0.9: unchanged
  EXPECT_NEAR(g.kp_per_m2, 0.36, test::kRoundOffTol);
  EXPECT_NEAR(g.kd_per_m, 0.84, test::kRoundOffTol);
  g = ScheduledGains(p, -3.0);  // w_eff = 0.3
  EXPECT_NEAR(std::sqrt(g.kp_per_m2) * 3.0, 0.9, test::kRoundOffTol);
  EXPECT_NEAR(g.kd_per_m / (2.0 * std::sqrt(g.kp_per_m2)), 0.7, test::kRoundOffTol);
}

TEST(DelayCompensatedTest, WithoutHorizonAndScheduleItIsTheChainedForm) {
  const Path path = MakeTest1Path();
  DelayCompensatedParams p;
  p.prediction_s = 0.0;
  DelayCompensatedTracker dc(p);
  const ChainedFormTracker cf(p.chained);
  for (double s : {10.0, 55.0, 60.0, 120.0}) {
    const PathPoint m = path.At(s);
    const Pose2 pose{m.x_m - 0.3 * std::sin(m.heading_rad), m.y_m + 0.3 * std::cos(m.heading_rad),
                     m.heading_rad + 0.05};
    const Projection proj = path.Project(pose.x_m, pose.y_m, pose.yaw_rad, s);
    const auto got = dc.Step(path, pose, 1.5, s, s);
    const auto want = cf.Step({proj.lateral_m, proj.heading_error_rad, proj.point.curvature_per_m,
                               proj.point.dcurvature_ds});
    EXPECT_NEAR(got.out.steer_rad, want.steer_rad, test::kRoundOffTol) << s;
  }
}

/// Closed loop with a pure transport delay between command and wheels (the wheels turn to the
/// command sent `delay_s` earlier); law every 0.1 s, bicycle at 10 ms. Returns the largest
/// excursion past the line (to the right) after a start `offset_m` to the left.
double OvershootWithDelay(bool compensate, double v_m_s, double delay_s, double offset_m, double* final_m) {
  const Path path = Line(400.0);
  DelayCompensatedParams p;
  p.chained.kp_per_m2 = 0.36;
  p.chained.kd_per_m = 1.2;  // w = 0.6, zeta = 1: no overshoot without delay
  p.prediction_s = compensate ? delay_s : 0.0;
  DelayCompensatedTracker law(p);
  BicycleState st{0.0, offset_m, 0.0};
  std::deque<std::pair<double, double>> sent;  // (time, steer)
  double wheels = 0.0, cmd = 0.0, over = 0.0;
  const double dt = 0.01;
  for (int i = 0; i * dt * v_m_s < 300.0; ++i) {
    const double t = i * dt;
    if (i % 10 == 0) {
      cmd = law.Step(path, {st.x_m, st.y_m, st.yaw_rad}, v_m_s, t, st.x_m).out.steer_rad;
      sent.emplace_back(t, cmd);
    }
    while (!sent.empty() && sent.front().first <= t - delay_s + 1e-9) {
      wheels = sent.front().second;
      sent.pop_front();
    }
    st = BicycleStep(st, v_m_s, wheels, kL, dt);
    over = std::max(over, -st.y_m);
  }
  *final_m = st.y_m;
  return over;
}

TEST(DelayCompensatedTest, ThePredictionRestoresTheDampingThatADelayTakes) {
  // 10 km/h, 0.5 s delay (1.4 m of travel at w = 0.6 rad/m): the plain chained form overshoots
  // by far; with the delay predicted exactly the loop is the delay-free one shifted in time.
  double final_plain = 0.0, final_dc = 0.0;
  const double plain = OvershootWithDelay(false, 10.0 / 3.6, 0.5, 1.0, &final_plain);
  const double dc = OvershootWithDelay(true, 10.0 / 3.6, 0.5, 1.0, &final_dc);
  EXPECT_GT(plain, 0.3);
  EXPECT_LT(dc, 0.02);
  EXPECT_LT(std::abs(final_dc), 1e-3);
}

TEST(DelayCompensatedTest, StepAllocatesNothing) {
  const Path path = MakeTest1Path();
  DelayCompensatedParams p;
  p.prediction_s = 0.4;
  p.max_bandwidth_rad_per_s = 0.9;
  DelayCompensatedTracker law(p);
  double sum = 0.0;
  const long before = ehsteer::testing::AllocationCount();
  for (int i = 0; i < 5000; ++i) {
    const PathPoint m = path.At(i * 0.03);
    sum += law.Step(path, {m.x_m, m.y_m + 0.1 * std::sin(i * 0.01), m.heading_rad}, 1.5, i * 0.1, m.s_m)
               .out.steer_rad;
  }
  EXPECT_EQ(ehsteer::testing::AllocationCount(), before);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(DelayCompensatedTest, TheCrabEstimateIsTheSideSlipOfAnArcTrack) {
  // The rear axle moves along yaw + beta (constant crab) while turning at a constant rate.
  for (double beta : {0.0, 0.035, -0.05}) {
    CrabEstimator est(2.0);
    Pose2 p{0.0, 0.0, 0.3};
    const double v = 0.6, yaw_rate = 0.1, dt = 0.1;
    EXPECT_EQ(est.crab_rad(), 0.0);
    for (int i = 0; i < 60; ++i) {
      est.Push(i * dt, p);
      p.x_m += v * dt * std::cos(p.yaw_rad + beta + 0.5 * yaw_rate * dt);
      p.y_m += v * dt * std::sin(p.yaw_rad + beta + 0.5 * yaw_rate * dt);
      p.yaw_rad += yaw_rate * dt;
    }
    // Each 0.1 s step is a chord at the mid-step course, so the window's chord is exact on the arc.
    EXPECT_NEAR(est.crab_rad(), beta, kCrabTolRad) << beta;
  }
  // No slip on a weaving track (curvature changing sign): the estimate stays near 0, where the
  // chord of the window against its mean end heading would read the weave as slip.
  CrabEstimator weave(2.0);
  Pose2 q{0.0, 0.0, 0.0};
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double yaw_next = 0.2 * std::sin(0.15 * (i + 1));
    weave.Push(i * 0.1, q);
    if (i > 25) worst = std::max(worst, std::abs(weave.crab_rad()));
    const double mid = 0.5 * (q.yaw_rad + yaw_next);
    q = {q.x_m + 0.15 * std::cos(mid), q.y_m + 0.15 * std::sin(mid), yaw_next};
  }
  EXPECT_LT(worst, 1e-9);
  CrabEstimator slow(2.0);  // a chord under 0.2 m: no estimate
  for (int i = 0; i < 30; ++i) slow.Push(i * 0.1, {0.001 * i, 0.0005 * i, 0.0});
  EXPECT_EQ(slow.crab_rad(), 0.0);
  EXPECT_THROW(CrabEstimator{0.0}, ConfigError);
}

TEST(DelayCompensatedTest, BadInputsAndParamsAreNamed) {
  DelayCompensatedParams p;
  p.prediction_s = 5.0;
  try {
    DelayCompensatedTracker law(p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tracker.prediction_s"), std::string::npos) << e.what();
  }
  p.prediction_s = 0.4;
  p.max_bandwidth_rad_per_s = -1.0;
  EXPECT_THROW(DelayCompensatedTracker{p}, ConfigError);
  p.max_bandwidth_rad_per_s = 0.0;
  DelayCompensatedTracker law(p);
  const Path path = Line(10.0);
  const auto r = law.Step(path, {std::nan(""), 0.0, 0.0}, 1.0, 0.0, 0.0);
  EXPECT_EQ(r.out.status, TrackerStatus::kNonFiniteInput);
  EXPECT_EQ(r.out.steer_rad, 0.0);
  EXPECT_EQ(law.history().size(), 0u);
}

}  // namespace
}  // namespace ehsteer::guidance
