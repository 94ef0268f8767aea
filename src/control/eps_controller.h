// The EPS module's own controller (the baseline steering system, SYSTEM.md 2 and 7).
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
// Step is pure: no allocation, no I/O, no clock.
#pragma once

namespace ehsteer::control {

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
};

}  // namespace ehsteer::control
