// Tractor kinematics: kinematic bicycle model in a local ENU world frame (docs/system.md 9).
//
// Frames  : world x = east, y = north (ENU); body ISO 8855 (x forward, y left, z up);
//           yaw = heading of the body x axis, positive counter-clockwise from east [rad].
// Inputs  : speed v [m/s] (of the rear-axle centre, + = forward), steered front-wheel angle
//           delta [rad] (+ = left), clamped to +-max_steer_rad.
// State   : rear-axle centre (x, y) [m], yaw psi [rad] wrapped to (-pi, pi], and the two
//           disturbance processes below.
// Equations (no sliding, docs/system.md 9; plus optional ground disturbances):
//   r      = v tan(delta) / L + w_r                                   (yaw rate)
//   x_dot  = v cos(psi) - u_lat sin(psi),  y_dot = v sin(psi) + u_lat cos(psi),  psi_dot = r
//   u_lat, w_r: first-order Gauss-Markov processes (lateral slip velocity, yaw-rate roughness)
//     z_{k+1} = a z_k + sigma sqrt(1 - a^2) n_k,  a = exp(-dt / tau),  n_k ~ N(0, 1) (seeded),
//     exact discretisation: stationary std sigma and correlation time tau whatever dt is.
// Integration is exact for v, delta, u_lat, w_r held over dt (motion on a circular arc):
//   h = r dt / 2,  psi_m = psi + h,
//   dx = dt sinc(h) (v cos psi_m - u_lat sin psi_m),  dy = dt sinc(h) (v sin psi_m + u_lat cos
//   psi_m)
// Also: the steering-cylinder load measured on the field versus speed (docs/system.md 4.4).
// Equations and parameter sources: docs/vehicle.md.
#pragma once

#include <limits>
#include <random>

namespace ehsteer::vehicle {

struct TractorParams {
  /// TongYang TX803 wheelbase: not given in the brief; 2.2 m is a project choice typical of an
  /// 80 hp 4WD utility tractor.
  double wheelbase_m = 2.2;
  /// GNSS antenna on the cab roof, ahead of the rear-axle centre and above ground (project
  /// choice; the brief gives no mounting).
  double antenna_forward_m = 1.0;
  double antenna_height_m = 2.6;
  /// Mechanical steering limit of the front wheels (project choice, about 35 deg).
  double max_steer_rad = 0.61;

  /// Ground disturbances (off by default; defaults are "sandy-loam field" project choices).
  bool disturbances = false;
  double lateral_slip_std_m_s = 0.02;
  double lateral_slip_correlation_s = 2.0;
  double yaw_rate_noise_std_rad_s = 0.002;
  double yaw_rate_noise_correlation_s = 0.2;
  unsigned seed = 2;  // distinct defaults: no two noise sources share a random sequence

  void Validate() const;
};

struct TractorInputs {
  double speed_m_s = 0.0;
  double steer_rad = 0.0;
};

struct TractorState {
  double x_m = 0.0;  ///< east of the local origin, rear-axle centre
  double y_m = 0.0;  ///< north of the local origin, rear-axle centre
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;        ///< last applied yaw rate (kinematic + roughness)
  double lateral_slip_m_s = 0.0;      ///< current lateral slip velocity (body y)
  double yaw_rate_noise_rad_s = 0.0;  ///< current yaw-rate disturbance
};

struct Position3 {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
};

class Tractor {
 public:
  explicit Tractor(const TractorParams& params, const TractorState& initial = {});
  /// Advances dt_s. Returns false (and holds the state) for non-finite inputs or dt_s <= 0.
  bool Step(const TractorInputs& in, double dt_s);
  /// GNSS antenna position in the world frame (no roll or pitch: the antenna sits above the
  /// point antenna_forward_m ahead of the rear-axle centre).
  Position3 AntennaPosition() const;
  /// Kinematic turning radius of the rear-axle centre, L / tan(delta) [m] (+ = left); infinite
  /// for delta = 0.
  double TurningRadius(double steer_rad) const;

  const TractorState& state() const { return state_; }
  TractorState& mutable_state() { return state_; }
  const TractorParams& params() const { return params_; }

 private:
  TractorParams params_;
  TractorState state_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  // The disturbances' exp(-dt/T) and sqrt(1 - a^2) for the last step size, and tan of the last
  // steer: the same expressions, evaluated when their input changes (the step is constant, the
  // steer often held).
  double disturbance_dt_s_ = -1.0;
  double a_slip_ = 0.0, slip_gain_ = 0.0, a_yaw_ = 0.0, yaw_gain_ = 0.0;
  double tan_delta_rad_ = std::numeric_limits<double>::quiet_NaN(), tan_delta_ = 0.0;
};

/// Field-measured steering-cylinder force versus travel speed (docs/system.md 4.4):
/// 9380 N standing still, 1548 N at 1 km/h, 1165 N at 3 km/h; piecewise linear in |speed|
/// between those points and held at 1165 N above 3 km/h (see docs/vehicle.md for why).
double SteeringLoadFromSpeed(double speed_m_s);
/// The force with the front axle raised (no tyre contact) [N], docs/system.md 4.4.
inline constexpr double kFrontAxleRaisedLoadN = 656.0;
inline constexpr double kStandstillLoadN = 9380.0;
inline constexpr double kLoadAt1KmhN = 1548.0;
inline constexpr double kLoadAt3KmhN = 1165.0;

}  // namespace ehsteer::vehicle
