#include "vehicle/tractor.h"

#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/table.h"
#include "common/units.h"

namespace ehsteer::vehicle {
namespace {

constexpr double kKmhToMPerS = 1.0 / 3.6;

/// sin(h)/h, with its Taylor series where the quotient loses precision.
double Sinc(double h) {
  if (std::fabs(h) < 1e-4) return 1.0 - h * h / 6.0;
  return std::sin(h) / h;
}

const Table1D& LoadTable() {
  static const Table1D table({0.0, 1.0 * kKmhToMPerS, 3.0 * kKmhToMPerS},
                             {kStandstillLoadN, kLoadAt1KmhN, kLoadAt3KmhN});
  return table;
}

}  // namespace

void TractorParams::Validate() const {
  RequirePositive("tractor.wheelbase_m", wheelbase_m);
  RequireNonNegative("tractor.antenna_forward_m", antenna_forward_m);
  RequireNonNegative("tractor.antenna_height_m", antenna_height_m);
  RequireInRange("tractor.max_steer_rad", max_steer_rad, 0.0, 1.4);
  RequireNonNegative("tractor.lateral_slip_std_m_s", lateral_slip_std_m_s);
  RequirePositive("tractor.lateral_slip_correlation_s", lateral_slip_correlation_s);
  RequireNonNegative("tractor.yaw_rate_noise_std_rad_s", yaw_rate_noise_std_rad_s);
  RequirePositive("tractor.yaw_rate_noise_correlation_s", yaw_rate_noise_correlation_s);
}

Tractor::Tractor(const TractorParams& params, const TractorState& initial)
    : params_(params), state_(initial), rng_(params.seed) {
  params_.Validate();
  RequireFinite("tractor.initial.x_m", initial.x_m);
  RequireFinite("tractor.initial.y_m", initial.y_m);
  RequireFinite("tractor.initial.yaw_rad", initial.yaw_rad);
  state_.yaw_rad = WrapToPi(state_.yaw_rad);
}

bool Tractor::Step(const TractorInputs& in, double dt_s) {
  if (!std::isfinite(in.speed_m_s) || !std::isfinite(in.steer_rad) || !std::isfinite(dt_s) ||
      dt_s <= 0.0) {
    return false;
  }
  TractorState& s = state_;
  if (params_.disturbances) {
    if (dt_s != disturbance_dt_s_) {
      disturbance_dt_s_ = dt_s;
      a_slip_ = std::exp(-dt_s / params_.lateral_slip_correlation_s);
      slip_gain_ = std::sqrt(1.0 - a_slip_ * a_slip_);
      a_yaw_ = std::exp(-dt_s / params_.yaw_rate_noise_correlation_s);
      yaw_gain_ = std::sqrt(1.0 - a_yaw_ * a_yaw_);
    }
    s.lateral_slip_m_s = a_slip_ * s.lateral_slip_m_s + params_.lateral_slip_std_m_s * slip_gain_ * normal_(rng_);
    s.yaw_rate_noise_rad_s =
        a_yaw_ * s.yaw_rate_noise_rad_s + params_.yaw_rate_noise_std_rad_s * yaw_gain_ * normal_(rng_);
  } else {
    s.lateral_slip_m_s = 0.0;
    s.yaw_rate_noise_rad_s = 0.0;
  }
  const double delta = Clamp(in.steer_rad, -params_.max_steer_rad, params_.max_steer_rad);
  const double v = in.speed_m_s;
  const double u = s.lateral_slip_m_s;
  if (delta != tan_delta_rad_ || std::signbit(delta) != std::signbit(tan_delta_rad_)) {  // -0 too
    tan_delta_rad_ = delta;
    tan_delta_ = std::tan(delta);
  }
  const double r = v * tan_delta_ / params_.wheelbase_m + s.yaw_rate_noise_rad_s;
  const double h = 0.5 * r * dt_s;
  const double psi_m = s.yaw_rad + h;
  const double chord = dt_s * Sinc(h);
  const double c = std::cos(psi_m);
  const double sn = std::sin(psi_m);
  s.x_m += chord * (v * c - u * sn);
  s.y_m += chord * (v * sn + u * c);
  s.yaw_rad = WrapToPi(s.yaw_rad + r * dt_s);
  s.yaw_rate_rad_s = r;
  return true;
}

Position3 Tractor::AntennaPosition() const {
  return {state_.x_m + params_.antenna_forward_m * std::cos(state_.yaw_rad),
          state_.y_m + params_.antenna_forward_m * std::sin(state_.yaw_rad),
          params_.antenna_height_m};
}

double Tractor::TurningRadius(double steer_rad) const {
  const double t = std::tan(steer_rad);
  if (t == 0.0) return std::numeric_limits<double>::infinity();
  return params_.wheelbase_m / t;
}

double SteeringLoadFromSpeed(double speed_m_s) {
  if (!std::isfinite(speed_m_s)) return kStandstillLoadN;
  return LoadTable()(std::fabs(speed_m_s));
}

}  // namespace ehsteer::vehicle
