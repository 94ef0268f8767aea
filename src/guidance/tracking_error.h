// The thesis's path-tracking evaluation (docs/system.md 10): RMS tracking error of a driven
// trajectory, computed against the path geometry (not the nearest recorded sample), separately
// on straights and curves:
//   straight: e = perpendicular distance to the segment's line
//   curve   : e = | distance to the turn centre - R |
//   RMSE = sqrt( sum(e^2) / n )   over the samples that project onto that kind of segment.
// Each sample is projected onto the path with Path::Project, hinted by the previous sample's s
// (the first sample searches the whole path), so rows close in space are not confused.
// Polyline pieces count as straights. Offline (not per-tick); throws ConfigError on bad input.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "guidance/path.h"

namespace ehsteer::guidance {

struct TrackingErrorParams {
  double search_window_m = Path::kDefaultWindowM;
  void Validate() const;
};

struct TrackingErrorResult {
  double rms_straight_m = 0.0;         ///< 0 when no sample lies on a straight
  std::optional<double> rms_curve_m;   ///< empty when no sample lies on a curve
  std::size_t straight_samples = 0;
  std::size_t curve_samples = 0;
  /// Each sample's signed error, positive LEFT of the path: on a straight the signed
  /// perpendicular distance, on an arc -d (|p - centre| - R) (d = +1 left turn): outside a left
  /// turn is right of the path.
  std::vector<double> errors_m;
};

/// xs_m, ys_m: the reference point's (rear-axle centre's) track, same non-zero length.
TrackingErrorResult ComputeTrackingError(const Path& path, std::span<const double> xs_m,
                                         std::span<const double> ys_m,
                                         const TrackingErrorParams& params = {});

}  // namespace ehsteer::guidance
