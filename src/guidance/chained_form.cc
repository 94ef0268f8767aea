#include "guidance/chained_form.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace ehsteer::guidance {
namespace {

/// Below this, 1 - c y is treated as the singular point (the vehicle at the turn centre).
constexpr double kMinOneMinusCy = 1e-3;

}  // namespace

void ChainedFormParams::Validate() const {
  RequirePositive("wheelbase_m", wheelbase_m);
  RequirePositive("kp_per_m2", kp_per_m2);
  RequirePositive("kd_per_m", kd_per_m);
  RequireInRange("max_steer_rad", max_steer_rad, 1e-6, std::numbers::pi / 2.0 - 1e-6);
}

ChainedFormTracker::ChainedFormTracker(const ChainedFormParams& params) : params_(params) {
  params_.Validate();
}

TrackerOutputs ChainedFormTracker::Step(const ChainedFormInputs& in) const {
  return Step(in, params_.kp_per_m2, params_.kd_per_m);
}

TrackerOutputs ChainedFormTracker::Step(const ChainedFormInputs& in, double kp_per_m2, double kd_per_m) const {
  TrackerOutputs out;
  const double y = in.lateral_m;
  const double th = in.heading_error_rad;
  const double c = in.curvature_per_m;
  const double dc = in.dcurvature_ds;
  if (!std::isfinite(y) || !std::isfinite(th) || !std::isfinite(c) || !std::isfinite(dc)) {
    out.status = TrackerStatus::kNonFiniteInput;
    return out;
  }
  const double a = 1.0 - c * y;
  const double cos_th = std::cos(th);
  if (a < kMinOneMinusCy || cos_th <= 0.0) {
    out.status = TrackerStatus::kSingular;
    return out;
  }
  const double tan_th = std::tan(th);
  const double u = dc * y * tan_th - kd_per_m * a * tan_th - kp_per_m2 * y +
                   c * a * tan_th * tan_th;
  const double bracket = cos_th * cos_th * cos_th / (a * a) * u + c * cos_th / a;
  const double delta = std::atan(params_.wheelbase_m * bracket);
  out.steer_rad = std::clamp(delta, -params_.max_steer_rad, params_.max_steer_rad);
  out.status = out.steer_rad == delta ? TrackerStatus::kOk : TrackerStatus::kSaturated;
  return out;
}

}  // namespace ehsteer::guidance
