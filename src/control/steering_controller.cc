#include "control/steering_controller.h"

#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/units.h"
#include "control/controller_common.h"

namespace ehsteer::control {

void SteeringControllerParams::Validate() const {
  RequireInRange("controller.kp_per_s", kp_per_s, 0.0, 1000.0);
  RequirePositive("controller.max_rate_deg_s", max_rate_deg_s);
  RequireInRange("controller.max_setpoint", max_setpoint, 1.0, 250.0);
  RequireInRange("controller.tau_dt_s", tau_dt_s, 0.0, 2.0);
  RequirePositive("controller.transform_a", transform_a);
  RequireNonNegative("controller.transform_b_per_deg_s", transform_b_per_deg_s);
  RequireNonNegative("controller.sf_threshold_deg", sf_threshold_deg);
  RequireInRange("controller.sf_impulse", sf_impulse, 0.0, 250.0);
  RequireInRange("controller.sf_duration_s", sf_duration_s, 0.0, 1.0);
  RequireInRange("controller.low_pass_cutoff_hz", low_pass_cutoff_hz, 0.01, 1000.0);
  RequireInRange("controller.target_rate_filter_s", target_rate_filter_s, 0.0, 1.0);
  RequireNonNegative("controller.direction_deadband_deg_s", direction_deadband_deg_s);
  direction_hysteresis.Validate("controller.direction");
  RequireInRange("controller.smith_dead_time_s", smith_dead_time_s, 0.0, 1.0);
  RequireInRange("controller.smith_spool_lag_s", smith_spool_lag_s, 0.0, 1.0);
  RequireInRange("controller.smith_kp_per_s", smith_kp_per_s, 0.0, 100.0);
  RequireInRange("controller.smith_ki_per_s2", smith_ki_per_s2, 0.0, 100.0);
  RequireInRange("controller.smith_integral_limit_deg_s", smith_integral_limit_deg_s, 0.0, 50.0);
  RequireInRange("controller.smith_feedforward", smith_feedforward, 0.0, 2.0);
  RequireInRange("controller.smith_accel_feedforward", smith_accel_feedforward, 0.0, 2.0);
}

SteeringController::SteeringController(const SteeringControllerParams& params)
    : params_(params), k_sp_(params.max_setpoint / params.max_rate_deg_s), detector_(params.direction_hysteresis) {
  params_.Validate();
}

void SteeringController::Reset() {
  rate_.Reset();
  direction_ = 0;
  sf_.Reset();
  detector_.Reset();
}

SteeringControllerOutputs SteeringController::Step(const SteeringControllerInputs& in, double dt_s) {
  SteeringControllerOutputs out = BeginStep(in, dt_s, impulses_);
  if (out.status != ControllerStatus::kOk) {
    Reset();
    return out;
  }
  const auto& p = params_;
  if (rate_.Prime(in.target_deg)) {
    measured_f_ = in.measured_deg;
    target_f_ = in.target_deg;
  }
  const double alpha_lp = dt_s / (dt_s + 1.0 / (2.0 * kPi * p.low_pass_cutoff_hz));
  const bool prefilter = p.low_pass == LowPass::kTarget;
  if (prefilter) {
    target_f_ += alpha_lp * (in.target_deg - target_f_);
  } else {
    target_f_ = in.target_deg;
  }
  if (p.low_pass == LowPass::kMeasured) {
    measured_f_ += alpha_lp * (in.measured_deg - measured_f_);
  } else {
    measured_f_ = in.measured_deg;
  }
  // Target rate: backward difference through a first-order filter (the target arrives
  // quantised to 0.01 deg, so a raw difference is noisy). A prefiltered target is
  // differentiated after the prefilter: the caller's rate is that of the raw target.
  const double given_rate = prefilter ? std::numeric_limits<double>::quiet_NaN() : in.target_rate_deg_s;
  const double target_rate = rate_.Update(target_f_, given_rate, dt_s, p.target_rate_filter_s);

  const double e = target_f_ - measured_f_;
  const double x = k_sp_ * p.kp_per_s * e;
  if (p.dead_band) {
    out.sp_proportional =
        x == 0.0 ? 0.0 : Sign(x) * p.transform_a * std::exp(p.transform_b_per_deg_s / k_sp_ * std::fabs(x));
  } else {
    out.sp_proportional = x;
  }
  if (p.dead_time) out.sp_dead_time = k_sp_ * p.kp_per_s * p.tau_dt_s * target_rate;

  if (p.static_friction) {
    int dir = 0;
    if (p.direction == DirectionDetection::kHysteresis) {
      dir = detector_.Update(target_f_, dt_s);
    } else {
      if (target_rate > p.direction_deadband_deg_s) dir = 1;
      if (target_rate < -p.direction_deadband_deg_s) dir = -1;
    }
    if (dir != 0 && dir != direction_) {
      direction_ = dir;
      sf_.armed = true;
    }
    // Armed only with direction_ != 0 (it is set then), so the impulse's d != 0 test is the rule's.
    out.sp_static_friction =
        sf_.Update(direction_, e, p.sf_threshold_deg, p.sf_impulse, p.sf_duration_s, dt_s, impulses_);
  }
  out.error_deg = e;
  out.target_rate_deg_s = target_rate;
  out.impulses = impulses_;
  out.setpoint = Clamp(out.sp_dead_time + out.sp_proportional + out.sp_static_friction,
                       -p.max_setpoint, p.max_setpoint);
  return out;
}

}  // namespace ehsteer::control
