#include "guidance/geometric_trackers.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"
#include "common/units.h"
#include "guidance/path.h"

namespace ehsteer::guidance {
namespace {

constexpr double kMaxSteerLimitRad = std::numbers::pi / 2.0 - 1e-6;
constexpr double kMinGoalDistanceM = 1e-6;

TrackerOutputs Clamp(double delta, double max_steer_rad) {
  TrackerOutputs out;
  out.steer_rad = std::clamp(delta, -max_steer_rad, max_steer_rad);
  out.status = out.steer_rad == delta ? TrackerStatus::kOk : TrackerStatus::kSaturated;
  return out;
}

}  // namespace

void PurePursuitParams::Validate() const {
  RequirePositive("wheelbase_m", wheelbase_m);
  RequirePositive("lookahead_m", lookahead_m);
  RequireInRange("max_steer_rad", max_steer_rad, 1e-6, kMaxSteerLimitRad);
}

PurePursuitTracker::PurePursuitTracker(const PurePursuitParams& params) : params_(params) {
  params_.Validate();
}

TrackerOutputs PurePursuitTracker::Step(const PurePursuitInputs& in) const {
  if (!std::isfinite(in.x_m) || !std::isfinite(in.y_m) || !std::isfinite(in.yaw_rad) ||
      !std::isfinite(in.goal_x_m) || !std::isfinite(in.goal_y_m)) {
    return {0.0, TrackerStatus::kNonFiniteInput};
  }
  const double dx = in.goal_x_m - in.x_m;
  const double dy = in.goal_y_m - in.y_m;
  const double l = std::hypot(dx, dy);
  if (l < kMinGoalDistanceM) return {0.0, TrackerStatus::kSingular};
  const double alpha = WrapToPi(std::atan2(dy, dx) - in.yaw_rad);
  return Clamp(std::atan(2.0 * params_.wheelbase_m * std::sin(alpha) / l), params_.max_steer_rad);
}

void StanleyParams::Validate() const {
  RequirePositive("gain_per_s", gain_per_s);
  RequirePositive("softening_m_s", softening_m_s);
  RequireInRange("max_steer_rad", max_steer_rad, 1e-6, kMaxSteerLimitRad);
}

StanleyTracker::StanleyTracker(const StanleyParams& params) : params_(params) {
  params_.Validate();
}

TrackerOutputs StanleyTracker::Step(const StanleyInputs& in) const {
  if (!std::isfinite(in.front_lateral_m) || !std::isfinite(in.heading_error_rad) ||
      !std::isfinite(in.speed_m_s)) {
    return {0.0, TrackerStatus::kNonFiniteInput};
  }
  const double delta =
      -WrapToPi(in.heading_error_rad) -
      std::atan(params_.gain_per_s * in.front_lateral_m /
                (params_.softening_m_s + std::abs(in.speed_m_s)));
  return Clamp(delta, params_.max_steer_rad);
}

}  // namespace ehsteer::guidance
