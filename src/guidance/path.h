// A reference path for auto-guidance (docs/system.md 9): a chain of segments - straight AB lines,
// circular arcs and waypoint polylines (a polyline is stored as its straight pieces) -
// parametrised by arc length s from 0 at the start.
//
// Frame: local ENU metres; heading positive counter-clockwise from east; curvature and lateral
// deviation positive LEFT.
// Geometry of one segment at local distance u in [0, length]:
//   line: p = a + u (cos h, sin h),                 heading h,             c = 0
//   arc : phi = phi0 + d u / R,  p = centre + R (cos phi, sin phi),
//         heading = phi + d pi/2,                   c = d / R   (d = +1 left/CCW, -1 right/CW)
//   dc/ds = 0 on both (kept in PathPoint for the control law and for future clothoids).
// Projection: the closest point M of the path to (x, y); lateral deviation
//   y_lat = t x (p - M) = cos(h) (py - My) - sin(h) (px - Mx)   (positive left of the path)
//   heading error th = wrap(yaw - h) to (-pi, pi].
// With a hint s the search only visits segments overlapping [hint - window, hint + window], so
// adjacent rows of a field (close in space, far in s) are not confused; NaN hint: whole path.
// Project and At allocate nothing; paths are built once, before the control loop.
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace ehsteer::guidance {

struct PathPoint {
  double s_m = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double curvature_per_m = 0.0;
  double dcurvature_ds = 0.0;  ///< [1/m^2]
};

enum class SegmentKind { kLine, kArc };

/// One segment; fields not used by its kind are zero.
struct Segment {
  SegmentKind kind = SegmentKind::kLine;
  double s0_m = 0.0;        ///< arc length at its start
  double length_m = 0.0;
  double start_x_m = 0.0;   ///< line: point A
  double start_y_m = 0.0;
  double heading_rad = 0.0; ///< line: heading A -> B
  double centre_x_m = 0.0;  ///< arc
  double centre_y_m = 0.0;
  double radius_m = 0.0;
  double start_angle_rad = 0.0;  ///< polar angle of the arc's start point about the centre
  int direction = 1;             ///< +1 counter-clockwise (left turn), -1 clockwise (right)
};

struct Projection {
  PathPoint point;               ///< closest point M on the path
  double lateral_m = 0.0;        ///< signed, positive left of the path
  double heading_error_rad = 0.0;///< yaw - path heading, wrapped to (-pi, pi]
  std::size_t segment_index = 0;
};

struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

class Path {
 public:
  static constexpr double kDefaultWindowM = 10.0;

  /// Appends the straight line A -> B; throws ConfigError when A == B or non-finite.
  void AddLine(double ax_m, double ay_m, double bx_m, double by_m);
  /// Appends a circular arc; sweep_rad > 0, direction +1 (CCW, left) or -1 (CW, right).
  void AddArc(double centre_x_m, double centre_y_m, double radius_m, double start_angle_rad,
              double sweep_rad, int direction);
  /// Appends a waypoint polyline as straight pieces (duplicate consecutive points dropped);
  /// its corners have a heading jump and zero curvature.
  void AddPolyline(std::span<const Waypoint> points);
  /// Continue from the current end pose (the path must not be empty).
  void AddStraight(double length_m);
  void AddTurn(double radius_m, double sweep_rad, int direction);

  double length_m() const { return length_m_; }
  bool empty() const { return segments_.empty(); }
  const std::vector<Segment>& segments() const { return segments_; }
  PathPoint Start() const { return At(0.0); }
  PathPoint End() const { return At(length_m_); }

  /// The point at arc length s (clamped to [0, length]). The path must not be empty.
  PathPoint At(double s_m) const;
  /// Closest point to (x, y) near hint_s (see the header comment). The path must not be empty.
  Projection Project(double x_m, double y_m, double yaw_rad,
                     double hint_s_m = std::numeric_limits<double>::quiet_NaN(),
                     double window_m = kDefaultWindowM) const;

 private:
  void Append(Segment seg);
  std::size_t SegmentAt(double s_m) const;

  std::vector<Segment> segments_;
  double length_m_ = 0.0;
};

/// Point on a segment at local distance u (not clamped).
PathPoint SegmentPoint(const Segment& seg, double u_m);

/// Thesis Test 1 (docs/system.md 10): three parallel straight rows of line_length_m, heading east,
/// west, east, joined by two U-turn semicircles of turn_radius_m (left, then right), so the row
/// spacing is 2 * turn_radius_m. Starts at (0, 0) heading east.
struct Test1PathParams {
  double line_length_m = 50.0;
  double turn_radius_m = 5.0;
  void Validate() const;
  friend bool operator==(const Test1PathParams&, const Test1PathParams&) = default;
};
Path MakeTest1Path(const Test1PathParams& params = {});

/// Thesis Test 2: one straight line of length_m from (0, 0) heading east.
struct Test2PathParams {
  double length_m = 100.0;
  void Validate() const;
  friend bool operator==(const Test2PathParams&, const Test2PathParams&) = default;
};
Path MakeTest2Path(const Test2PathParams& params = {});

}  // namespace ehsteer::guidance
