#include "guidance/path.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::guidance {
namespace {

constexpr double kGeomTolM = 1e-9;
constexpr double kAngleTolRad = 1e-9;
constexpr double kJointStepM = 1e-7;  ///< either side of a joint
constexpr double kJointTolM = 1e-6;

TEST(PathTest, ProjectsOntoALineWithSignedLateralAndHeadingError) {
  Path path;
  path.AddLine(0.0, 0.0, 10.0, 0.0);
  const Projection left = path.Project(3.0, 2.0, 0.1);
  EXPECT_NEAR(left.point.s_m, 3.0, kGeomTolM);
  EXPECT_NEAR(left.lateral_m, 2.0, kGeomTolM);
  EXPECT_NEAR(left.heading_error_rad, 0.1, kAngleTolRad);
  EXPECT_NEAR(path.Project(4.0, -1.5, 0.0).lateral_m, -1.5, kGeomTolM);
}

TEST(PathTest, ProjectsOntoADiagonalLine) {
  Path path;
  path.AddLine(1.0, 1.0, 4.0, 5.0);  // length 5, heading atan2(4, 3)
  const Projection p = path.Project(1.0 + 3.0 - 4.0, 1.0 + 4.0 + 3.0, 0.0);  // s 5, left 5
  EXPECT_NEAR(path.length_m(), 5.0, kGeomTolM);
  EXPECT_NEAR(p.point.s_m, 5.0, kGeomTolM);
  EXPECT_NEAR(p.lateral_m, 5.0, kGeomTolM);
}

TEST(PathTest, ProjectsOntoALeftArcWithPositiveLateralInside) {
  Path path;
  path.AddArc(0.0, 0.0, 10.0, -kPi / 2.0, kPi, 1);  // from (0, -10) heading east, CCW
  const Projection p = path.Project(7.0, 7.0, 3.0 * kPi / 4.0);
  EXPECT_NEAR(p.point.s_m, 10.0 * 3.0 * kPi / 4.0, kGeomTolM);
  EXPECT_NEAR(p.lateral_m, 10.0 - std::hypot(7.0, 7.0), kGeomTolM);
  EXPECT_NEAR(p.point.heading_rad, 3.0 * kPi / 4.0, kAngleTolRad);
  EXPECT_NEAR(p.heading_error_rad, 0.0, kAngleTolRad);
  EXPECT_NEAR(p.point.curvature_per_m, 0.1, kGeomTolM);
}

TEST(PathTest, ProjectsOntoARightArcWithNegativeLateralInside) {
  Path path;
  path.AddArc(0.0, 0.0, 10.0, kPi / 2.0, kPi, -1);  // from (0, 10) heading east, CW
  const Projection p = path.Project(7.0, 7.0, 0.0);
  EXPECT_NEAR(p.point.s_m, 10.0 * kPi / 4.0, kGeomTolM);
  EXPECT_NEAR(p.lateral_m, -(10.0 - std::hypot(7.0, 7.0)), kGeomTolM);
  EXPECT_NEAR(p.point.heading_rad, -kPi / 4.0, kAngleTolRad);
  EXPECT_NEAR(p.point.curvature_per_m, -0.1, kGeomTolM);
}

TEST(PathTest, ProjectionOutsideAnArcsSweepGoesToTheNearerEnd) {
  Path path;
  path.AddArc(0.0, 0.0, 10.0, 0.0, kPi / 2.0, 1);  // (10, 0) -> (0, 10)
  EXPECT_NEAR(path.Project(10.0, -3.0, 0.0).point.s_m, 0.0, kGeomTolM);
  EXPECT_NEAR(path.Project(-3.0, 10.0, 0.0).point.s_m, path.length_m(), kGeomTolM);
}

TEST(PathTest, Test1PathIsThreeRowsJoinedByTwoUTurns) {
  const Path path = MakeTest1Path();
  ASSERT_EQ(path.segments().size(), 5u);
  EXPECT_NEAR(path.length_m(), 150.0 + 2.0 * 5.0 * kPi, kGeomTolM);
  const PathPoint end = path.End();
  EXPECT_NEAR(end.x_m, 50.0, kJointTolM);
  EXPECT_NEAR(end.y_m, 20.0, kJointTolM);
  EXPECT_NEAR(end.heading_rad, 0.0, kAngleTolRad);
  const PathPoint row2 = path.At(50.0 + 5.0 * kPi + 25.0);
  EXPECT_NEAR(row2.x_m, 25.0, kJointTolM);
  EXPECT_NEAR(row2.y_m, 10.0, kJointTolM);
  EXPECT_NEAR(std::abs(row2.heading_rad), kPi, kAngleTolRad);
}

TEST(PathTest, Test1PathIsContinuousInPositionAndHeadingAtEveryJoint) {
  const Path path = MakeTest1Path();
  for (std::size_t i = 1; i < path.segments().size(); ++i) {
    const double s = path.segments()[i].s0_m;
    const PathPoint before = path.At(s - kJointStepM);
    const PathPoint after = path.At(s + kJointStepM);
    EXPECT_NEAR(before.x_m, after.x_m, kJointTolM) << "joint " << i;
    EXPECT_NEAR(before.y_m, after.y_m, kJointTolM) << "joint " << i;
    EXPECT_NEAR(WrapToPi(before.heading_rad - after.heading_rad), 0.0, kJointTolM)
        << "joint " << i;
  }
}

TEST(PathTest, Test1PathCurvatureIsZeroOnRowsAndPlusMinusOneOverRInTurns) {
  const Path path = MakeTest1Path();
  const double half_turn = 5.0 * kPi / 2.0;
  EXPECT_NEAR(path.At(25.0).curvature_per_m, 0.0, kGeomTolM);
  EXPECT_NEAR(path.At(50.0 + half_turn).curvature_per_m, 0.2, kGeomTolM);
  EXPECT_NEAR(path.At(100.0 + 5.0 * kPi + half_turn).curvature_per_m, -0.2, kGeomTolM);
  EXPECT_NEAR(path.At(50.0 + half_turn).dcurvature_ds, 0.0, kGeomTolM);
  const PathPoint apex = path.At(50.0 + half_turn);
  EXPECT_NEAR(apex.x_m, 55.0, kJointTolM);
  EXPECT_NEAR(apex.y_m, 5.0, kJointTolM);
}

TEST(PathTest, HintKeepsTheProjectionOnTheCurrentRowWhenTheNextRowIsNearer) {
  const Path path = MakeTest1Path();
  const Projection on_row1 = path.Project(25.0, 7.0, 0.0, 25.0);
  EXPECT_EQ(on_row1.segment_index, 0u);
  EXPECT_NEAR(on_row1.lateral_m, 7.0, kGeomTolM);
  const Projection global = path.Project(25.0, 7.0, 0.0);
  EXPECT_EQ(global.segment_index, 2u);
  EXPECT_NEAR(global.lateral_m, 3.0, kGeomTolM);  // row 2 heads west: y = 7 is on its left
}

TEST(PathTest, HintKeepsTheProjectionNearItOnAFullCircle) {
  Path path;
  path.AddArc(0.0, 0.0, 10.0, 0.0, 2.0 * kPi, 1);
  // (10, -0.1) is next to both ends of the circle; the hint picks the end being driven.
  const double near_end_s = path.length_m() - 10.0 * std::atan(0.1 / 10.0);
  EXPECT_NEAR(path.Project(10.0, -0.1, 0.0, path.length_m() - 1.0).point.s_m, near_end_s,
              kGeomTolM);
  EXPECT_LT(path.Project(10.0, 0.1, 0.0, 1.0).point.s_m, 1.0);
  // A hint beyond the end is clamped, not rejected.
  EXPECT_NEAR(path.Project(10.0, -0.1, 0.0, 1e6).point.s_m, near_end_s, kGeomTolM);
}

TEST(PathTest, PolylineIsItsStraightPieces) {
  const std::vector<Waypoint> points = {{0.0, 0.0}, {10.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}};
  Path path;
  path.AddPolyline(points);
  EXPECT_EQ(path.segments().size(), 2u);
  EXPECT_NEAR(path.length_m(), 20.0, kGeomTolM);
  const PathPoint p = path.At(15.0);
  EXPECT_NEAR(p.x_m, 10.0, kGeomTolM);
  EXPECT_NEAR(p.y_m, 5.0, kGeomTolM);
  EXPECT_NEAR(p.heading_rad, kPi / 2.0, kAngleTolRad);
  EXPECT_NEAR(path.Project(12.0, 4.0, 0.0).point.s_m, 14.0, kGeomTolM);
}

TEST(PathTest, AtClampsOutsideThePath) {
  const Path path = MakeTest2Path();
  EXPECT_NEAR(path.At(-5.0).x_m, 0.0, kGeomTolM);
  EXPECT_NEAR(path.At(500.0).x_m, 100.0, kGeomTolM);
}

TEST(PathTest, BadGeometryThrowsConfigError) {
  Path path;
  EXPECT_THROW(path.AddLine(1.0, 1.0, 1.0, 1.0), ConfigError);
  EXPECT_THROW(path.AddArc(0.0, 0.0, -1.0, 0.0, 1.0, 1), ConfigError);
  EXPECT_THROW(path.AddArc(0.0, 0.0, 1.0, 0.0, 1.0, 0), ConfigError);
  EXPECT_THROW(path.AddArc(0.0, 0.0, 1.0, 0.0, 7.0, 1), ConfigError);
  EXPECT_THROW(MakeTest1Path({50.0, 0.0}), ConfigError);
  EXPECT_THROW(MakeTest2Path({-1.0}), ConfigError);
}

}  // namespace
}  // namespace ehsteer::guidance
