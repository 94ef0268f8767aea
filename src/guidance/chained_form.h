// Chained-form path-tracking law (docs/system.md 9; Thuilot, Cariou, Martinet, Berducat), for the
// kinematic bicycle referred to the rear-axle centre and the path point M closest to it:
//   s_dot  = v cos(th) / (1 - c y),   y_dot = v sin(th),
//   th_dot = v ( tan(delta)/L - c cos(th) / (1 - c y) )
// Inputs : lateral deviation y [m] (+ left), heading error th [rad] (vehicle - path),
//          path curvature c [1/m] (+ left) and dc/ds [1/m^2] at M.
// Output : front-wheel steer angle delta [rad] (+ left), clamped to +-max_steer_rad.
// Law (published form, with the dc/ds term the thesis omits; a = 1 - c y):
//   delta = arctan( L [ cos^3(th)/a^2 ( dc/ds y tan(th) - Kd a tan(th) - Kp y + c a tan^2(th) )
//                       + c cos(th)/a ] )
// In the chained coordinates a1 = s, a2 = y, a3 = a tan(th) the model becomes da2/ds = a3,
// da3/ds = u, and the law is u = -Kd a3 - Kp a2, so y'' + Kd y' + Kp y = 0 in path distance
// (exactly, not only linearised, while the steer is not clamped): the response does not depend
// on speed. Valid while a > 0 and |th| < pi/2; outside, Step returns kSingular and zero steer.
// Step is pure: no allocation, no I/O, no clock; non-finite inputs give 0 and a fault status.
#pragma once

namespace ehsteer::guidance {

struct ChainedFormParams {
  double wheelbase_m = 2.2;
  double kp_per_m2 = 0.09;    ///< Kp = w^2, w = 0.3 rad/m
  double kd_per_m = 0.6;      ///< Kd = 2 zeta w, zeta = 1 (critically damped)
  double max_steer_rad = 0.61;///< about 35 deg

  void Validate() const;
};

struct ChainedFormInputs {
  double lateral_m = 0.0;
  double heading_error_rad = 0.0;
  double curvature_per_m = 0.0;
  double dcurvature_ds = 0.0;  ///< [1/m^2]
};

enum class TrackerStatus { kOk, kSaturated, kSingular, kNonFiniteInput };

struct TrackerOutputs {
  double steer_rad = 0.0;
  TrackerStatus status = TrackerStatus::kOk;
};

class ChainedFormTracker {
 public:
  explicit ChainedFormTracker(const ChainedFormParams& params);
  TrackerOutputs Step(const ChainedFormInputs& in) const;
  /// The same law with gains kp, kd in place of the params' (speed-scheduled gains).
  TrackerOutputs Step(const ChainedFormInputs& in, double kp_per_m2, double kd_per_m) const;
  const ChainedFormParams& params() const { return params_; }

 private:
  ChainedFormParams params_;
};

}  // namespace ehsteer::guidance
