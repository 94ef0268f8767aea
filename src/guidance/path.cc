#include "guidance/path.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::guidance {
namespace {

constexpr double kMinSegmentM = 1e-9;

/// Closest local distance u in [0, length] on one segment to (x, y).
double ClosestU(const Segment& seg, double x_m, double y_m) {
  if (seg.kind == SegmentKind::kLine) {
    const double u = (x_m - seg.start_x_m) * std::cos(seg.heading_rad) +
                     (y_m - seg.start_y_m) * std::sin(seg.heading_rad);
    return std::clamp(u, 0.0, seg.length_m);
  }
  const double dx = x_m - seg.centre_x_m;
  const double dy = y_m - seg.centre_y_m;
  if (dx == 0.0 && dy == 0.0) return 0.0;  // every point is equally close; take the start
  // Angle travelled from the start, in the arc's own direction, in [0, 2 pi).
  double travelled = seg.direction * (std::atan2(dy, dx) - seg.start_angle_rad);
  travelled = std::fmod(travelled, 2.0 * kPi);
  if (travelled < 0.0) travelled += 2.0 * kPi;
  const double u = travelled * seg.radius_m;
  if (u <= seg.length_m) return u;
  // Outside the swept part: the nearer end (by the angle left to either end).
  const double past_end = u - seg.length_m;
  const double before_start = 2.0 * kPi * seg.radius_m - u;
  return past_end < before_start ? seg.length_m : 0.0;
}

}  // namespace

PathPoint SegmentPoint(const Segment& seg, double u_m) {
  PathPoint p;
  p.s_m = seg.s0_m + u_m;
  if (seg.kind == SegmentKind::kLine) {
    p.x_m = seg.start_x_m + u_m * std::cos(seg.heading_rad);
    p.y_m = seg.start_y_m + u_m * std::sin(seg.heading_rad);
    p.heading_rad = seg.heading_rad;
    return p;
  }
  const double phi = seg.start_angle_rad + seg.direction * u_m / seg.radius_m;
  p.x_m = seg.centre_x_m + seg.radius_m * std::cos(phi);
  p.y_m = seg.centre_y_m + seg.radius_m * std::sin(phi);
  p.heading_rad = WrapToPi(phi + seg.direction * kPi / 2.0);
  p.curvature_per_m = seg.direction / seg.radius_m;
  return p;
}

void Path::Append(Segment seg) {
  seg.s0_m = length_m_;
  length_m_ += seg.length_m;
  segments_.push_back(seg);
}

void Path::AddLine(double ax_m, double ay_m, double bx_m, double by_m) {
  RequireFinite("line.ax_m", ax_m);
  RequireFinite("line.ay_m", ay_m);
  RequireFinite("line.bx_m", bx_m);
  RequireFinite("line.by_m", by_m);
  const double len = std::hypot(bx_m - ax_m, by_m - ay_m);
  if (len < kMinSegmentM) {
    ThrowConfigError("line.length_m", fmt::format("{}", len), "A and B must differ");
  }
  Segment seg;
  seg.kind = SegmentKind::kLine;
  seg.length_m = len;
  seg.start_x_m = ax_m;
  seg.start_y_m = ay_m;
  seg.heading_rad = std::atan2(by_m - ay_m, bx_m - ax_m);
  Append(seg);
}

void Path::AddArc(double centre_x_m, double centre_y_m, double radius_m, double start_angle_rad,
                  double sweep_rad, int direction) {
  RequireFinite("arc.centre_x_m", centre_x_m);
  RequireFinite("arc.centre_y_m", centre_y_m);
  RequirePositive("arc.radius_m", radius_m);
  RequireFinite("arc.start_angle_rad", start_angle_rad);
  RequireInRange("arc.sweep_rad", sweep_rad, kMinSegmentM, 2.0 * kPi);
  if (direction != 1 && direction != -1) {
    ThrowConfigError("arc.direction", fmt::format("{}", direction), "must be +1 or -1");
  }
  Segment seg;
  seg.kind = SegmentKind::kArc;
  seg.length_m = radius_m * sweep_rad;
  seg.centre_x_m = centre_x_m;
  seg.centre_y_m = centre_y_m;
  seg.radius_m = radius_m;
  seg.start_angle_rad = start_angle_rad;
  seg.direction = direction;
  Append(seg);
}

void Path::AddPolyline(std::span<const Waypoint> points) {
  if (points.size() < 2) {
    ThrowConfigError("polyline.size", fmt::format("{}", points.size()), "needs 2 or more points");
  }
  bool any = false;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Waypoint& a = points[i - 1];
    const Waypoint& b = points[i];
    if (std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) < kMinSegmentM) continue;
    AddLine(a.x_m, a.y_m, b.x_m, b.y_m);
    any = true;
  }
  if (!any) ThrowConfigError("polyline", "all points equal", "has zero length");
}

void Path::AddStraight(double length_m) {
  EHSTEER_CHECK(!segments_.empty());
  RequirePositive("straight.length_m", length_m);
  const PathPoint e = End();
  AddLine(e.x_m, e.y_m, e.x_m + length_m * std::cos(e.heading_rad),
          e.y_m + length_m * std::sin(e.heading_rad));
}

void Path::AddTurn(double radius_m, double sweep_rad, int direction) {
  EHSTEER_CHECK(!segments_.empty());
  RequirePositive("turn.radius_m", radius_m);
  const PathPoint e = End();
  const double d = direction;  // validated by AddArc
  // The centre lies radius_m to the left (d = +1) or right (d = -1) of the end pose.
  const double cx = e.x_m - d * radius_m * std::sin(e.heading_rad);
  const double cy = e.y_m + d * radius_m * std::cos(e.heading_rad);
  AddArc(cx, cy, radius_m, std::atan2(e.y_m - cy, e.x_m - cx), sweep_rad, direction);
}

std::size_t Path::SegmentAt(double s_m) const {
  // The last segment whose start is <= s.
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), s_m,
                                   [](double s, const Segment& seg) { return s < seg.s0_m; });
  return it == segments_.begin() ? 0 : static_cast<std::size_t>(it - segments_.begin()) - 1;
}

PathPoint Path::At(double s_m) const {
  EHSTEER_CHECK(!segments_.empty());
  const double s = std::isfinite(s_m) ? std::clamp(s_m, 0.0, length_m_) : 0.0;
  const Segment& seg = segments_[SegmentAt(s)];
  return SegmentPoint(seg, std::clamp(s - seg.s0_m, 0.0, seg.length_m));
}

Projection Path::Project(double x_m, double y_m, double yaw_rad, double hint_s_m,
                         double window_m) const {
  EHSTEER_CHECK(!segments_.empty());
  std::size_t first = 0;
  std::size_t last = segments_.size() - 1;
  const bool windowed = std::isfinite(hint_s_m) && std::isfinite(window_m) && window_m >= 0.0;
  const double hint_s = windowed ? std::clamp(hint_s_m, 0.0, length_m_) : 0.0;
  if (windowed) {
    first = SegmentAt(hint_s - window_m);
    last = SegmentAt(hint_s + window_m);
  }
  double best_d2 = std::numeric_limits<double>::infinity();
  Projection best;
  for (std::size_t i = first; i <= last; ++i) {
    const Segment& seg = segments_[i];
    double u = ClosestU(seg, x_m, y_m);
    if (windowed) {
      // Keep the answer inside the window so that a far part of a long segment (or of a full
      // circle) cannot win; a vehicle beyond the window is followed by up to window_m a call.
      const double hi = std::clamp(hint_s + window_m - seg.s0_m, 0.0, seg.length_m);
      const double lo = std::clamp(hint_s - window_m - seg.s0_m, 0.0, hi);
      u = std::clamp(u, lo, hi);
    }
    const PathPoint p = SegmentPoint(seg, u);
    const double d2 = (x_m - p.x_m) * (x_m - p.x_m) + (y_m - p.y_m) * (y_m - p.y_m);
    if (d2 < best_d2) {
      best_d2 = d2;
      best.point = p;
      best.segment_index = i;
    }
  }
  const PathPoint& m = best.point;
  best.lateral_m =
      std::cos(m.heading_rad) * (y_m - m.y_m) - std::sin(m.heading_rad) * (x_m - m.x_m);
  best.heading_error_rad = WrapToPi(yaw_rad - m.heading_rad);
  return best;
}

void Test1PathParams::Validate() const {
  RequirePositive("line_length_m", line_length_m);
  RequirePositive("turn_radius_m", turn_radius_m);
}

Path MakeTest1Path(const Test1PathParams& params) {
  params.Validate();
  Path path;
  path.AddLine(0.0, 0.0, params.line_length_m, 0.0);
  path.AddTurn(params.turn_radius_m, kPi, 1);
  path.AddStraight(params.line_length_m);
  path.AddTurn(params.turn_radius_m, kPi, -1);
  path.AddStraight(params.line_length_m);
  return path;
}

void Test2PathParams::Validate() const { RequirePositive("length_m", length_m); }

Path MakeTest2Path(const Test2PathParams& params) {
  params.Validate();
  Path path;
  path.AddLine(0.0, 0.0, params.length_m, 0.0);
  return path;
}

}  // namespace ehsteer::guidance
