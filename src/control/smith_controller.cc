#include "control/smith_controller.h"

#include <algorithm>
#include <cmath>

#include "common/units.h"
#include "control/controller_common.h"

namespace ehsteer::control {

namespace {
constexpr double kAccelFilterRatio = 4.0;  // T_a = 4 T_r: the acceleration is a second difference
}

SmithController::SmithController(const SteeringControllerParams& params)
    : params_(params), detector_(params.direction_hysteresis) {
  params_.Validate();
}

void SmithController::Reset() {
  rate_.Reset();
  accel_f_ = 0.0;
  model_rate_ = 0.0;
  integral_ = 0.0;
  last_setpoint_ = 0.0;
  in_flight_.fill(0.0);
  head_ = 0;
  detector_.Reset();
  sf_.Reset();
}

double SmithController::ModelRate(double setpoint) const {
  const double mag = std::fabs(setpoint);
  if (mag <= params_.transform_a || params_.transform_b_per_deg_s <= 0.0) return 0.0;
  return Sign(setpoint) * std::log(mag / params_.transform_a) / params_.transform_b_per_deg_s;
}

double SmithController::SetpointFor(double rate_deg_s) const {
  if (rate_deg_s == 0.0) return 0.0;
  return Sign(rate_deg_s) * params_.transform_a * std::exp(params_.transform_b_per_deg_s * std::fabs(rate_deg_s));
}

SteeringControllerOutputs SmithController::Step(const SteeringControllerInputs& in, double dt_s) {
  SteeringControllerOutputs out = BeginStep(in, dt_s, impulses_);
  if (out.status != ControllerStatus::kOk) {
    Reset();
    return out;
  }
  rate_.Prime(in.target_deg);
  const auto& p = params_;
  // Target rate and acceleration (the same filtered difference as the thesis controller).
  const double last_rate = rate_.rate_deg_s;
  const double rate_f = rate_.Update(in.target_deg, in.target_rate_deg_s, dt_s, p.target_rate_filter_s);
  const double accel_tc = kAccelFilterRatio * p.target_rate_filter_s;
  accel_f_ += dt_s / (dt_s + accel_tc) * ((rate_f - last_rate) / dt_s - accel_f_);

  // Predictor: the model's motion for the set-points of the last N steps is still in flight.
  model_rate_ += dt_s / (dt_s + p.smith_spool_lag_s) * (ModelRate(last_setpoint_) - model_rate_);
  in_flight_[head_] = model_rate_ * dt_s;
  head_ = (head_ + 1) % kMaxDelaySteps;
  const auto n = static_cast<std::size_t>(
      std::clamp(std::lround(p.smith_dead_time_s / dt_s), 0L, static_cast<long>(kMaxDelaySteps)));
  double in_flight_deg = 0.0;
  for (std::size_t j = 1; j <= n; ++j) in_flight_deg += in_flight_[(head_ + kMaxDelaySteps - j) % kMaxDelaySteps];
  const double predicted = in.measured_deg + in_flight_deg;

  const double h = p.smith_dead_time_s + p.target_rate_filter_s;
  const double target_p =
      in.target_deg + p.smith_feedforward * h * rate_f + p.smith_accel_feedforward * 0.5 * h * h * accel_f_;
  const double e = target_p - predicted;
  const double demand = p.smith_feedforward * rate_f + p.smith_kp_per_s * e + integral_;
  out.sp_proportional = SetpointFor(demand);

  // Static-friction impulse, armed by the hysteresis direction (no chatter on a noisy target).
  if (p.static_friction) {
    const int dir = detector_.Update(in.target_deg, dt_s);
    if (detector_.changed()) sf_.armed = true;
    out.sp_static_friction =
        sf_.Update(dir, e, p.sf_threshold_deg, p.sf_impulse, p.sf_duration_s, dt_s, impulses_);
  }
  const double raw_sp = out.sp_proportional + out.sp_static_friction;
  out.setpoint = Clamp(raw_sp, -p.max_setpoint, p.max_setpoint);
  // Integral with anti-windup: frozen while saturated in the direction it would grow.
  const bool saturated = out.setpoint != raw_sp;
  if (!saturated || e * raw_sp < 0.0) {
    integral_ = Clamp(integral_ + p.smith_ki_per_s2 * e * dt_s, -p.smith_integral_limit_deg_s,
                      p.smith_integral_limit_deg_s);
  }
  last_setpoint_ = out.setpoint;
  out.error_deg = e;
  out.target_rate_deg_s = rate_f;
  out.predicted_deg = predicted;
  out.impulses = impulses_;
  return out;
}

}  // namespace ehsteer::control
