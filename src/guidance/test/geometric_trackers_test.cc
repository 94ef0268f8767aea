#include "guidance/geometric_trackers.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "common/error.h"
#include "guidance/path.h"
#include "guidance/test/bicycle_sim.h"

namespace ehsteer::guidance {
namespace {

using testing::BicycleState;
using testing::BicycleStep;

constexpr double kDt = 0.01;
constexpr double kSpeedMPerS = 2.0 / 3.6;
constexpr double kWheelbaseM = 2.5;
constexpr double kConvergedTolM = 0.02;
constexpr double kDistanceM = 60.0;

TEST(PurePursuitTest, ConvergesFromA1mOffsetOnAStraightLine) {
  const PurePursuitTracker tracker(PurePursuitParams{});
  const Path path = MakeTest2Path();
  BicycleState state{0.0, 1.0, 0.0};
  double hint_s = 0.0;
  Projection proj = path.Project(state.x_m, state.y_m, state.yaw_rad, hint_s);
  while (proj.point.s_m < kDistanceM) {
    const PathPoint goal = path.At(proj.point.s_m + tracker.params().lookahead_m);
    const TrackerOutputs out =
        tracker.Step({state.x_m, state.y_m, state.yaw_rad, goal.x_m, goal.y_m});
    ASSERT_LE(std::abs(out.steer_rad), tracker.params().max_steer_rad);
    state = BicycleStep(state, kSpeedMPerS, out.steer_rad, kWheelbaseM, kDt);
    hint_s = proj.point.s_m;
    proj = path.Project(state.x_m, state.y_m, state.yaw_rad, hint_s);
  }
  EXPECT_LT(std::abs(proj.lateral_m), kConvergedTolM);
  EXPECT_LT(std::abs(proj.heading_error_rad), 0.01);
}

TEST(PurePursuitTest, SteersLeftTowardsAGoalOnTheLeft) {
  const PurePursuitTracker tracker(PurePursuitParams{});
  EXPECT_GT(tracker.Step({0.0, 0.0, 0.0, 4.0, 1.0}).steer_rad, 0.0);
  EXPECT_EQ(tracker.Step({1.0, 1.0, 0.0, 1.0, 1.0}).status, TrackerStatus::kSingular);
}

TEST(StanleyTest, ConvergesFromA1mOffsetOnAStraightLine) {
  const StanleyTracker tracker(StanleyParams{});
  const Path path = MakeTest2Path();
  BicycleState state{0.0, 1.0, 0.0};
  double hint_s = std::numeric_limits<double>::quiet_NaN();
  double lateral_m = 1.0;
  for (double s = 0.0; s < kDistanceM; s = path.Project(state.x_m, state.y_m, 0.0).point.s_m) {
    const double fx = state.x_m + kWheelbaseM * std::cos(state.yaw_rad);
    const double fy = state.y_m + kWheelbaseM * std::sin(state.yaw_rad);
    const Projection front = path.Project(fx, fy, state.yaw_rad, hint_s);
    hint_s = front.point.s_m;
    lateral_m = front.lateral_m;
    const TrackerOutputs out = tracker.Step({front.lateral_m, front.heading_error_rad, kSpeedMPerS});
    ASSERT_LE(std::abs(out.steer_rad), tracker.params().max_steer_rad);
    state = BicycleStep(state, kSpeedMPerS, out.steer_rad, kWheelbaseM, kDt);
  }
  EXPECT_LT(std::abs(lateral_m), kConvergedTolM);
}

TEST(GeometricTrackersTest, BadParamsAndInputsAreRejected) {
  PurePursuitParams pp;
  pp.lookahead_m = 0.0;
  EXPECT_THROW(PurePursuitTracker{pp}, ConfigError);
  StanleyParams st;
  st.softening_m_s = 0.0;
  EXPECT_THROW(StanleyTracker{st}, ConfigError);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(StanleyTracker(StanleyParams{}).Step({nan, 0.0, 1.0}).status,
            TrackerStatus::kNonFiniteInput);
}

}  // namespace
}  // namespace ehsteer::guidance
