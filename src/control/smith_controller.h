// A delay-aware steering controller for the EHPV: a Smith predictor built on the identified
// model of the thesis (the inverse valve transform, docs/system.md 4.2, read forwards as a rate
// model) and the valve's transport delay, with target prediction over that delay, integral
// action on the predicted error and the static-friction impulse of docs/system.md 6 armed by a
// noise-scaled hysteresis on the target's direction (control/direction_detector.h).
//
// Inputs : SteeringControllerInputs (target, measured, engaged, optional target rate).
// Output : SteeringControllerOutputs: set-point in [-250, 250], its terms, the predicted angle.
// Parameters (SteeringControllerParams): transform_a, transform_b_per_deg_s (the rate model),
//   max_rate_deg_s / max_setpoint (k_sp), target_rate_filter_s (T_r), sf_* (the impulse),
//   direction_hysteresis, and smith_*: dead time T_d, spool lag T_s, gains Kp, Ki, the
//   integral clamp I_max, the feedforward share k_ff, the target-acceleration share k_a.
// Equations, per step of dt (u_j = set-points of past steps, newest last):
//   target rate  r_f += dt / (dt + T_r) * (r_raw - r_f);  accel a_f += dt / (dt + T_a) *
//                ((r_f - r_f_last) / dt - a_f),  T_a = 4 T_r
//   rate model   w(u) = sign(u) * max(0, ln(|u| / a) / b)          (inverse valve transform)
//                w_m += dt / (dt + T_s) * (w(u_{k-1}) - w_m)        spool lag
//   predictor    theta_hat = measured + sum_{j=1..N} w_m,j * dt,   N = round(T_d / dt)
//                (the motion already commanded that the sensor cannot show yet)
//   target       h = T_d + T_r;  target_p = target + k_ff h r_f + k_a h^2 / 2 a_f
//   error        e_p = target_p - theta_hat
//   integral     I += Ki e_p dt, clamped to +-I_max, frozen while the set-point saturates
//                and e_p would push it further
//   rate demand  w_d = k_ff r_f + Kp e_p + I
//   set-point    sp_p = sign(w_d) a exp(b |w_d|)  (0 when w_d = 0)
//   impulse      armed when the hysteresis direction changes; fires when |e_p| > e_th and
//                sign(e_p) = direction: +-I_sf for d seconds (as docs/system.md 6)
//   setpoint     = clamp(sp_p + sp_sf, -max_setpoint, max_setpoint)
// With a perfect model the loop the gains see is the delay-free integrator theta' = w(u):
// Kp sets its bandwidth without the dead time's phase loss; a model error shows up as
// measured - model mismatch one dead time later and is corrected by Kp and I.
// Step is pure: no allocation, no I/O, no clock; non-finite inputs give 0 and a fault status.
#pragma once

#include <array>
#include <cstdint>

#include "control/direction_detector.h"
#include "control/steering_controller.h"

namespace ehsteer::control {

class SmithController {
 public:
  /// The longest dead time the predictor holds, in control steps (1.28 s at 10 ms).
  static constexpr std::size_t kMaxDelaySteps = 128;

  explicit SmithController(const SteeringControllerParams& params);
  SteeringControllerOutputs Step(const SteeringControllerInputs& in, double dt_s);
  void Reset();
  const SteeringControllerParams& params() const { return params_; }
  /// The rate model w(u) [deg/s] for a set-point u.
  double ModelRate(double setpoint) const;
  /// The set-point the transform gives for a rate demand [deg/s].
  double SetpointFor(double rate_deg_s) const;

 private:
  SteeringControllerParams params_;
  TargetRateFilter rate_;  ///< r_f
  double accel_f_ = 0.0;
  double model_rate_ = 0.0;
  double integral_ = 0.0;
  double last_setpoint_ = 0.0;
  std::array<double, kMaxDelaySteps> in_flight_{};  ///< model motion per past step [deg]
  std::size_t head_ = 0;
  DirectionDetector detector_;
  StaticFrictionImpulse sf_;
  std::uint64_t impulses_ = 0;
};

}  // namespace ehsteer::control
