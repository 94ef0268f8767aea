#include "guidance/tracking_error.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "common/error.h"

namespace ehsteer::guidance {

void TrackingErrorParams::Validate() const { RequirePositive("search_window_m", search_window_m); }

TrackingErrorResult ComputeTrackingError(const Path& path, std::span<const double> xs_m,
                                         std::span<const double> ys_m,
                                         const TrackingErrorParams& params) {
  params.Validate();
  if (path.empty()) ThrowConfigError("path.segments", "0", "the path is empty");
  if (xs_m.empty() || xs_m.size() != ys_m.size()) {
    ThrowConfigError("trajectory.size", fmt::format("x {} / y {}", xs_m.size(), ys_m.size()),
                     "needs equal, non-zero numbers of x and y samples");
  }
  double sum_straight = 0.0;
  double sum_curve = 0.0;
  TrackingErrorResult result;
  double hint_s = std::numeric_limits<double>::quiet_NaN();
  result.errors_m.reserve(xs_m.size());
  for (std::size_t i = 0; i < xs_m.size(); ++i) {
    const double x = xs_m[i];
    const double y = ys_m[i];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      ThrowConfigError(fmt::format("trajectory[{}]", i), fmt::format("({}, {})", x, y),
                       "is not finite");
    }
    const Projection proj = path.Project(x, y, 0.0, hint_s, params.search_window_m);
    hint_s = proj.point.s_m;
    const Segment& seg = path.segments()[proj.segment_index];
    if (seg.kind == SegmentKind::kLine) {
      const double e = std::cos(seg.heading_rad) * (y - seg.start_y_m) -
                       std::sin(seg.heading_rad) * (x - seg.start_x_m);
      sum_straight += e * e;
      ++result.straight_samples;
      result.errors_m.push_back(e);
    } else {
      const double e = std::hypot(x - seg.centre_x_m, y - seg.centre_y_m) - seg.radius_m;
      sum_curve += e * e;
      ++result.curve_samples;
      result.errors_m.push_back(-seg.direction * e);
    }
  }
  if (result.straight_samples > 0) {
    result.rms_straight_m = std::sqrt(sum_straight / static_cast<double>(result.straight_samples));
  }
  if (result.curve_samples > 0) {
    result.rms_curve_m = std::sqrt(sum_curve / static_cast<double>(result.curve_samples));
  }
  return result;
}

}  // namespace ehsteer::guidance
