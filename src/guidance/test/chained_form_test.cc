#include "guidance/chained_form.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "common/error.h"
#include "guidance/path.h"
#include "guidance/test/bicycle_sim.h"

namespace ehsteer::guidance {
namespace {

/// The steering of the linearised law at errors of 1e-4: the nonlinear terms are of order 1e-12
constexpr double kSmallErrorLawTolRad = 1e-10;

using testing::BicycleState;
using testing::BicycleStep;

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 0.01;              ///< control and integration period [s]
constexpr double kSlowMPerS = 2.0 / 3.6;    ///< Test 1 speed
constexpr double kFastMPerS = 5.5 / 3.6;    ///< Test 2 speed
// The steer is held over each 10 ms step, a lag of half a step (3-8 mm of travel): the loop then
// deviates from the ideal response by under 1 mm, so these tolerances are about twice that.
constexpr double kResponseTolM = 0.002;  ///< y(s) against the ideal second-order response
constexpr double kSpeedInvarianceTolM = 0.001;
constexpr double kConvergedTolM = 0.002;
constexpr double kSteerTolRad = 1e-3;
constexpr double kLawTol = 1e-12;

struct Sample {
  double s_m;
  double lateral_m;
  double steer_rad;
};

/// Closed loop: bicycle + projection + chained-form law, until the path abscissa reaches s_end.
std::vector<Sample> RunClosedLoop(const Path& path, const ChainedFormParams& params, double v_m_s,
                                  BicycleState state, double s_end_m) {
  const ChainedFormTracker tracker(params);
  std::vector<Sample> log;
  double hint_s = std::numeric_limits<double>::quiet_NaN();
  for (int step = 0; step < 1'000'000; ++step) {
    const Projection proj = path.Project(state.x_m, state.y_m, state.yaw_rad, hint_s);
    hint_s = proj.point.s_m;
    if (proj.point.s_m >= s_end_m) break;
    const TrackerOutputs out = tracker.Step({proj.lateral_m, proj.heading_error_rad,
                                             proj.point.curvature_per_m,
                                             proj.point.dcurvature_ds});
    log.push_back({proj.point.s_m, proj.lateral_m, out.steer_rad});
    state = BicycleStep(state, v_m_s, out.steer_rad, params.wheelbase_m, kDt);
  }
  return log;
}

/// Lateral deviation at path abscissa s, linearly interpolated from the log.
double LateralAt(const std::vector<Sample>& log, double s_m) {
  for (std::size_t i = 1; i < log.size(); ++i) {
    if (log[i].s_m >= s_m) {
      const double f = (s_m - log[i - 1].s_m) / (log[i].s_m - log[i - 1].s_m);
      return log[i - 1].lateral_m + f * (log[i].lateral_m - log[i - 1].lateral_m);
    }
  }
  return log.back().lateral_m;
}

/// y'' + Kd y' + Kp y = 0 with y(0) = y0, y'(0) = 0 and Kd = 2 sqrt(Kp) (critically damped).
double CriticalResponse(double y0_m, double w_per_m, double s_m) {
  return y0_m * (1.0 + w_per_m * s_m) * std::exp(-w_per_m * s_m);
}

TEST(ChainedFormTest, LinearisesToPdOnYAndHeadingOnAStraight) {
  const ChainedFormParams p;
  const ChainedFormTracker tracker(p);
  const double y = 1e-4;
  const double th = -2e-4;
  const double expected = p.wheelbase_m * (-p.kd_per_m * th - p.kp_per_m2 * y);
  EXPECT_NEAR(tracker.Step({y, th, 0.0, 0.0}).steer_rad, expected, kSmallErrorLawTolRad);
}

TEST(ChainedFormTest, OnThePathItSteersTheArcsAckermannAngle) {
  const ChainedFormParams p;
  const ChainedFormTracker tracker(p);
  EXPECT_NEAR(tracker.Step({0.0, 0.0, 0.1, 0.0}).steer_rad, std::atan(p.wheelbase_m * 0.1),
              kLawTol);
  EXPECT_NEAR(tracker.Step({0.0, 0.0, -0.1, 0.0}).steer_rad, -std::atan(p.wheelbase_m * 0.1),
              kLawTol);
}

TEST(ChainedFormTest, MatchesThePrintedLawIncludingTheCurvatureDerivativeTerm) {
  const ChainedFormParams p;
  const ChainedFormTracker tracker(p);
  const double y = 0.4, th = 0.2, c = 0.05, dc = 0.01;
  const double a = 1.0 - c * y;
  const double t = std::tan(th);
  const double expected = std::atan(
      p.wheelbase_m * (std::pow(std::cos(th), 3) / (a * a) *
                           (dc * y * t - p.kd_per_m * a * t - p.kp_per_m2 * y + c * a * t * t) +
                       c * std::cos(th) / a));
  EXPECT_NEAR(tracker.Step({y, th, c, dc}).steer_rad, expected, kLawTol);
  EXPECT_NE(tracker.Step({y, th, c, dc}).steer_rad, tracker.Step({y, th, c, 0.0}).steer_rad);
}

TEST(ChainedFormTest, OffsetResponseInPathDistanceIsTheSameAt2And5_5KmH) {
  const ChainedFormParams p;  // Kp = 0.09, Kd = 0.6: critically damped, w = 0.3 per m
  const Path path = MakeTest2Path();
  const auto slow = RunClosedLoop(path, p, kSlowMPerS, {0.0, 1.0, 0.0}, 60.0);
  const auto fast = RunClosedLoop(path, p, kFastMPerS, {0.0, 1.0, 0.0}, 60.0);
  const double w = std::sqrt(p.kp_per_m2);
  for (double s = 2.0; s <= 50.0; s += 2.0) {
    EXPECT_NEAR(LateralAt(slow, s), CriticalResponse(1.0, w, s), kResponseTolM) << "s " << s;
    EXPECT_NEAR(LateralAt(fast, s), CriticalResponse(1.0, w, s), kResponseTolM) << "s " << s;
    EXPECT_NEAR(LateralAt(slow, s), LateralAt(fast, s), kSpeedInvarianceTolM) << "s " << s;
  }
  EXPECT_LT(std::abs(slow.back().lateral_m), kConvergedTolM);
  EXPECT_LT(std::abs(fast.back().lateral_m), kConvergedTolM);
}

TEST(ChainedFormTest, ConvergesOntoAnArcOfRadius10mFromOutside) {
  const ChainedFormParams p;
  Path path;
  path.AddArc(0.0, 10.0, 10.0, -kPi / 2.0, 2.0 * kPi, 1);  // from (0, 0) heading east, CCW
  const auto log = RunClosedLoop(path, p, kSlowMPerS, {0.0, -1.0, 0.0}, 55.0);
  const double w = std::sqrt(p.kp_per_m2);
  for (double s = 5.0; s <= 40.0; s += 5.0) {
    EXPECT_NEAR(LateralAt(log, s), CriticalResponse(-1.0, w, s), kResponseTolM) << "s " << s;
  }
  EXPECT_LT(std::abs(log.back().lateral_m), kConvergedTolM);
  EXPECT_NEAR(log.back().steer_rad, std::atan(p.wheelbase_m / 10.0), kSteerTolRad);
}

TEST(ChainedFormTest, NeverExceedsMaxSteerAndStillConvergesFromALargeOffset) {
  ChainedFormParams p;
  p.kp_per_m2 = 0.5;
  p.kd_per_m = 2.0 * std::sqrt(p.kp_per_m2);
  p.max_steer_rad = 0.5;
  const Path path = MakeTest2Path();
  const auto log = RunClosedLoop(path, p, kFastMPerS, {0.0, 3.0, 0.0}, 60.0);
  bool saturated = false;
  for (const Sample& sample : log) {
    ASSERT_LE(std::abs(sample.steer_rad), p.max_steer_rad);
    saturated = saturated || std::abs(sample.steer_rad) == p.max_steer_rad;
  }
  EXPECT_TRUE(saturated);
  EXPECT_LT(std::abs(log.back().lateral_m), kConvergedTolM);
}

TEST(ChainedFormTest, NonFiniteAndSingularInputsGiveZeroSteerAndAStatus) {
  const ChainedFormTracker tracker(ChainedFormParams{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const TrackerOutputs bad = tracker.Step({nan, 0.0, 0.0, 0.0});
  EXPECT_EQ(bad.status, TrackerStatus::kNonFiniteInput);
  EXPECT_EQ(bad.steer_rad, 0.0);
  const TrackerOutputs at_centre = tracker.Step({10.0, 0.0, 0.1, 0.0});  // 1 - c y = 0
  EXPECT_EQ(at_centre.status, TrackerStatus::kSingular);
  EXPECT_EQ(at_centre.steer_rad, 0.0);
  EXPECT_EQ(tracker.Step({0.0, kPi / 2.0 + 0.1, 0.0, 0.0}).status, TrackerStatus::kSingular);
}

TEST(ChainedFormTest, BadParamsThrowConfigError) {
  ChainedFormParams p;
  p.wheelbase_m = 0.0;
  EXPECT_THROW(ChainedFormTracker{p}, ConfigError);
  p = {};
  p.kd_per_m = -1.0;
  EXPECT_THROW(ChainedFormTracker{p}, ConfigError);
  p = {};
  p.max_steer_rad = 2.0;
  EXPECT_THROW(ChainedFormTracker{p}, ConfigError);
}

}  // namespace
}  // namespace ehsteer::guidance
