#include "guidance/tracking_error.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/test/tolerances.h"
#include "guidance/chained_form.h"
#include "guidance/path.h"
#include "guidance/test/bicycle_sim.h"

namespace ehsteer::guidance {
namespace {

constexpr double kRmsTolM = 1e-9;

struct Track {
  std::vector<double> xs;
  std::vector<double> ys;
};

/// Samples every spacing_m along the path (never exactly on a joint), offset to the left by
/// straight_left_m on lines and curve_left_m on arcs.
Track OffsetTrack(const Path& path, double spacing_m, double straight_left_m,
                  double curve_left_m) {
  Track t;
  for (double s = spacing_m / 2.0; s < path.length_m(); s += spacing_m) {
    const PathPoint p = path.At(s);
    const double left = p.curvature_per_m == 0.0 ? straight_left_m : curve_left_m;
    t.xs.push_back(p.x_m - left * std::sin(p.heading_rad));
    t.ys.push_back(p.y_m + left * std::cos(p.heading_rad));
  }
  return t;
}

TEST(TrackingErrorTest, ConstantOffsetOnTheStraightIsItsRmsAndThereIsNoCurve) {
  const Path path = MakeTest2Path();
  const Track t = OffsetTrack(path, 1.0, 0.1, 0.0);
  const TrackingErrorResult r = ComputeTrackingError(path, t.xs, t.ys);
  EXPECT_NEAR(r.rms_straight_m, 0.1, kRmsTolM);
  EXPECT_FALSE(r.rms_curve_m.has_value());
  EXPECT_EQ(r.straight_samples, t.xs.size());
}

TEST(TrackingErrorTest, AlternatingOffsetsGiveTheirRootMeanSquare) {
  const Path path = MakeTest2Path();
  std::vector<double> xs = {10.0, 20.0, 30.0, 40.0};
  std::vector<double> ys = {0.3, -0.3, 0.1, -0.1};
  const TrackingErrorResult r = ComputeTrackingError(path, xs, ys);
  EXPECT_NEAR(r.rms_straight_m, std::sqrt((0.09 + 0.09 + 0.01 + 0.01) / 4.0), kRmsTolM);
}

TEST(TrackingErrorTest, Test1PathSeparatesStraightAndCurveErrors) {
  const Path path = MakeTest1Path();
  const Track t = OffsetTrack(path, 0.5, 0.05, -0.2);  // arcs: 0.2 m outside the turn
  const TrackingErrorResult r = ComputeTrackingError(path, t.xs, t.ys);
  EXPECT_NEAR(r.rms_straight_m, 0.05, kRmsTolM);
  ASSERT_TRUE(r.rms_curve_m.has_value());
  EXPECT_NEAR(*r.rms_curve_m, 0.2, kRmsTolM);
  EXPECT_GT(r.curve_samples, 0u);
  EXPECT_EQ(r.straight_samples + r.curve_samples, t.xs.size());
  // Per sample, signed positive left, on both turn directions (a left then a right U-turn).
  ASSERT_EQ(r.errors_m.size(), t.xs.size());
  std::size_t i = 0;
  for (double s = 0.25; s < path.length_m(); s += 0.5, ++i) {
    const double want = path.At(s).curvature_per_m == 0.0 ? 0.05 : -0.2;
    EXPECT_NEAR(r.errors_m[i], want, test::kClosedFormTol) << "s = " << s;
  }
}

TEST(TrackingErrorTest, UsesThePathGeometryNotTheNearestSampleSoSparseTracksAreExact) {
  const Path path = MakeTest1Path();
  const Track t = OffsetTrack(path, 3.0, -0.07, 0.15);
  const TrackingErrorResult r = ComputeTrackingError(path, t.xs, t.ys);
  EXPECT_NEAR(r.rms_straight_m, 0.07, kRmsTolM);
  ASSERT_TRUE(r.rms_curve_m.has_value());
  EXPECT_NEAR(*r.rms_curve_m, 0.15, kRmsTolM);
}

TEST(TrackingErrorTest, BadTrajectoriesThrowConfigError) {
  const Path path = MakeTest2Path();
  const std::vector<double> two = {1.0, 2.0};
  const std::vector<double> one = {1.0};
  const std::vector<double> none;
  EXPECT_THROW(ComputeTrackingError(path, two, one), ConfigError);
  EXPECT_THROW(ComputeTrackingError(path, none, none), ConfigError);
  EXPECT_THROW(ComputeTrackingError(Path{}, one, one), ConfigError);
}

TEST(TrackingErrorTest, ChainedFormDrivesTest1At2KmHWithSmallErrorsOnStraightsAndCurves) {
  const Path path = MakeTest1Path();
  const ChainedFormParams params;
  const ChainedFormTracker tracker(params);
  constexpr double kDt = 0.01;
  constexpr double kSpeedMPerS = 2.0 / 3.6;
  testing::BicycleState state{0.0, 0.0, 0.0};
  Track t;
  double hint_s = 0.0;
  for (Projection proj = path.Project(0.0, 0.0, 0.0, hint_s);
       proj.point.s_m < path.length_m() - 1.0;
       proj = path.Project(state.x_m, state.y_m, state.yaw_rad, hint_s)) {
    hint_s = proj.point.s_m;
    t.xs.push_back(state.x_m);
    t.ys.push_back(state.y_m);
    const TrackerOutputs out = tracker.Step({proj.lateral_m, proj.heading_error_rad,
                                             proj.point.curvature_per_m,
                                             proj.point.dcurvature_ds});
    state = testing::BicycleStep(state, kSpeedMPerS, out.steer_rad, params.wheelbase_m, kDt);
  }
  const TrackingErrorResult r = ComputeTrackingError(path, t.xs, t.ys);
  // The law is exact for this model and the steer is instantaneous, so only the steer held over
  // each step is left (measured: 0.2 mm straight, 0.6 mm curve); a real steering actuator's
  // rate limit and lag are what make the curve error large in the field.
  constexpr double kIdealLoopRmsTolM = 0.002;
  EXPECT_LT(r.rms_straight_m, kIdealLoopRmsTolM);
  ASSERT_TRUE(r.rms_curve_m.has_value());
  EXPECT_LT(*r.rms_curve_m, kIdealLoopRmsTolM);
}

}  // namespace
}  // namespace ehsteer::guidance
