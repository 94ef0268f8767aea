// The EPS module's own controller (the baseline steering system, docs/system.md 2 and 7).
//
// The module follows Target Angle with its motor on the steering column. It converts the target
// steered angle to a column angle with its configured steering ratio and runs a PID on the
// column angle its motor encoder measures (motor angle / gear ratio: the gear backlash and the
// column's compliance lie outside this loop). The PID's output is the motor current reference,
// given here as the torque it stands for (Kt i); the drive's current regulator and the motor
// are in the plant (plant/hydrostatic_valve.h). There is no motion profile: how fast the column
// turns comes out of the torque limit against the column's reaction and inertia.
// It has no wheel-angle feedback: the orbitrol's dead band shows up as steady error, which is
// what the thesis measured on the EPS.
//   r = ratio * target,  e = r - theta_enc
//   w_f += dt / (dt + T_d) * ((theta_enc - theta_enc_last) / dt - w_f)   (derivative on measurement)
//   T_col = Kp e + I - Kd w_f,   T_m = clamp(T_col / N, +-T_lim)
//   I += Ki e dt (clamped to +-I_lim), only while T_m is not saturated or e unwinds it
// Thermal (I2t) protection of the motor: h' = ((T_m / T_cont)^2 - h) / tau_th; T_lim = T_peak
// until h reaches 1, then T_cont until h falls back below 0.9.
// kind = "delay_aware" (beyond the thesis; its remedy "an additional control algorithm that
// considers the delay characteristics of the actuator", docs/system.md 4.3): the reference is built
// from the target predicted over the module's delay, plus the orbitrol's dead band in the wanted
// direction (the column must lead the metering rotor by it for oil to flow):
//   r_f += dt / (dt + T_p) * ((target - target_last) / dt - r_f)          target rate
//   a_f += dt / (dt + T_p) * ((r_f - r_f_last) / dt - a_f)                target acceleration
//   target_p = target + H r_f + k_a H^2 / 2 a_f                          H = predict_horizon_s
//   dir      = hysteresis direction of r_f (control/direction_detector.h)
//   r        = ratio * target_p + dir * deadband_column_deg     (then the same PID as above)
// kind = "pid" (the default) is the thesis's module unchanged.
// Step is pure: no allocation, no I/O, no clock.
#pragma once

#include "control/direction_detector.h"

namespace ehsteer::control {

enum class EpsControllerKind { kPid, kDelayAware };
const char* ToString(EpsControllerKind kind);

struct EpsControllerParams {
  double column_per_wheel_deg = 12.0;     ///< steering ratio configured in the module
  double kp_nm_per_deg = 0.03;            ///< column torque per degree of column error
  double ki_nm_per_deg_s = 0.08;
  double kd_nm_s_per_deg = 0.01;
  double derivative_filter_s = 0.005;
  double integral_limit_nm = 3.0;         ///< anti-windup clamp (column torque)
  double gear_ratio = 3.5;                ///< motor turns per column turn (the plant's)
  double peak_torque_nm = 0.84;           ///< the motor's peak torque (current limit)
  double continuous_torque_nm = 0.52;     ///< the motor's continuous torque (thermal limit)
  double thermal_time_constant_s = 20.0;  ///< I2t model of the winding
  EpsControllerKind kind = EpsControllerKind::kPid;
  // kind = "delay_aware"
  double predict_horizon_s = 0.6;         ///< H: the EPS's 0.42 s dead time plus its loop's lag (docs/controllers.md)
  double predict_filter_s = 0.05;         ///< T_p: filter of the target's rate and acceleration
  double predict_accel = 1.0;             ///< k_a: share of the acceleration term
  double deadband_column_deg = 0.0;       ///< column lead in the wanted direction (off: it did not help)
  DirectionDetectorParams direction;      ///< hysteresis of the wanted direction

  void Validate() const;
};

struct EpsControllerInputs {
  double target_wheel_deg = 0.0;
  double encoder_column_deg = 0.0;  ///< motor encoder, in column degrees
  bool engaged = false;
};

struct EpsControllerOutputs {
  double motor_torque_nm = 0.0;     ///< torque command: Kt x the current reference
  double column_reference_deg = 0.0;
  double predicted_target_deg = 0.0;  ///< delay_aware: the target one horizon ahead (else the target)
  double torque_limit_nm = 0.0;     ///< the limit in force (peak, or continuous after I2t)
  bool saturated = false;
};

class EpsController {
 public:
  explicit EpsController(const EpsControllerParams& params);
  EpsControllerOutputs Step(const EpsControllerInputs& in, double dt_s);
  void Reset(double encoder_column_deg);
  const EpsControllerParams& params() const { return params_; }
  /// I2t state: 1 = the winding at its continuous-torque temperature rise.
  double thermal_load() const { return heat_; }
  bool thermally_limited() const { return folded_back_; }

 private:
  void Heat(double torque_nm, double dt_s);

  EpsControllerParams params_;
  double integral_ = 0.0;
  double last_encoder_ = 0.0;
  double rate_f_ = 0.0;
  double heat_ = 0.0;
  bool folded_back_ = false;
  bool primed_ = false;
  // delay_aware
  double last_target_ = 0.0;
  double target_rate_ = 0.0;
  double target_accel_ = 0.0;
  DirectionDetector detector_;
};

}  // namespace ehsteer::control
