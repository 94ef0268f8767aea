// What the two EHPV steering controllers (control/steering_controller.h, the thesis law, and
// control/smith_controller.h, the Smith predictor) do alike at the start of every step.
//
// Inputs : SteeringControllerInputs (target, measured, engaged, optional target rate; defined
//          here, shared by both), dt [s].
// Output : BeginStep: the outputs a step starts from, status kOk when it may run, else the
//          status a step that must not run returns;
//          TargetRateFilter: the filtered target rate r_f [deg/s].
// Equations (docs/system.md 6, per step of dt):
//   gate         non-finite target or measured, or dt not a finite positive number
//                  -> kNonFiniteInput;  not engaged -> kDisengaged;  else kOk
//   raw rate     r_raw = the caller's rate when given (finite), else (x - x_last) / dt
//                (x_last = x on the first step after a reset: the first rate is 0)
//   filter       r_f += dt / (dt + T_r) * (r_raw - r_f)
//   impulse      StaticFrictionImpulse: armed by the caller (its direction changed); fires once
//                when armed, d != 0, |e| > e_th and sign(e) = d: +-I_sf for the next T_sf seconds
// All are pure: no allocation, no I/O, no clock; nothing throws.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "common/units.h"

namespace ehsteer::control {

struct SteeringControllerInputs {
  double target_deg = 0.0;
  double measured_deg = 0.0;
  bool engaged = false;
  /// The target's rate when the caller knows it better than a difference over this step can
  /// (e.g. from the target frames' own timestamps, immune to the control loop's jitter) [deg/s];
  /// NaN: difference the target over dt.
  double target_rate_deg_s = std::numeric_limits<double>::quiet_NaN();
};

enum class ControllerStatus { kOk, kDisengaged, kNonFiniteInput };

struct SteeringControllerOutputs {
  double setpoint = 0.0;
  double sp_proportional = 0.0;  ///< after the dead-band transform when enabled
  double sp_dead_time = 0.0;
  double sp_static_friction = 0.0;
  double error_deg = 0.0;
  double target_rate_deg_s = 0.0;
  double predicted_deg = std::numeric_limits<double>::quiet_NaN();  ///< smith: wheel angle one dead time ahead
  std::uint64_t impulses = 0;  ///< static-friction impulses fired since construction (not reset)
  ControllerStatus status = ControllerStatus::kDisengaged;
};

/// The outputs a step starts from: the impulse count so far and the status, kOk when the step
/// may run on `in` with `dt_s`; otherwise the fault or disengaged status the step returns (after
/// resetting the controller).
inline SteeringControllerOutputs BeginStep(const SteeringControllerInputs& in, double dt_s,
                                           std::uint64_t impulses) {
  SteeringControllerOutputs out;
  out.impulses = impulses;
  if (!std::isfinite(in.target_deg) || !std::isfinite(in.measured_deg) || !(dt_s > 0.0) ||
      !std::isfinite(dt_s)) {
    out.status = ControllerStatus::kNonFiniteInput;
  } else if (!in.engaged) {
    out.status = ControllerStatus::kDisengaged;
  } else {
    out.status = ControllerStatus::kOk;
  }
  return out;
}

/// The target rate: a backward difference (or the caller's rate) through a first-order filter.
struct TargetRateFilter {
  bool primed = false;
  double last_target_deg = 0.0;
  double rate_deg_s = 0.0;  ///< r_f

  void Reset() {
    primed = false;
    rate_deg_s = 0.0;
  }
  /// On the first step after a reset: x_last = target; true then (the caller primes its own state).
  bool Prime(double target_deg) {
    if (primed) return false;
    primed = true;
    last_target_deg = target_deg;
    return true;
  }
  /// One step: `given_rate_deg_s` is used when finite (pass NaN to differentiate `target_deg`).
  double Update(double target_deg, double given_rate_deg_s, double dt_s, double filter_s) {
    const double raw_rate =
        std::isfinite(given_rate_deg_s) ? given_rate_deg_s : (target_deg - last_target_deg) / dt_s;
    last_target_deg = target_deg;
    const double alpha = dt_s / (dt_s + filter_s);
    rate_deg_s += alpha * (raw_rate - rate_deg_s);
    return rate_deg_s;
  }
};

/// The static-friction impulse of docs/system.md 6 (the firing and the hold, not the arming rule).
struct StaticFrictionImpulse {
  bool armed = false;
  double remaining_s = 0.0;
  int direction = 0;

  void Reset() {
    armed = false;
    remaining_s = 0.0;
    direction = 0;
  }
  /// One step with wanted direction `dir` and error `error_deg`: the impulse's set-point term
  /// (0 when none is held); a firing counts in `impulses`.
  double Update(int dir, double error_deg, double threshold_deg, double impulse, double duration_s,
                double dt_s, std::uint64_t& impulses) {
    if (armed && dir != 0 && std::fabs(error_deg) > threshold_deg && Sign(error_deg) == dir) {
      armed = false;
      remaining_s = duration_s;
      direction = dir;
      ++impulses;
    }
    double sp = 0.0;
    if (remaining_s > 0.0) {
      sp = direction * impulse;
      remaining_s -= dt_s;
    }
    return sp;
  }
};

}  // namespace ehsteer::control
