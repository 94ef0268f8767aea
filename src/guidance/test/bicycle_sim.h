// Test-only exact kinematic bicycle (rear-axle reference, no slip), integrated with RK4 while
// the steer is held over the step:  x' = v cos(yaw), y' = v sin(yaw), yaw' = v tan(delta) / L.
#pragma once

#include <cmath>

namespace ehsteer::guidance::testing {

struct BicycleState {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

inline BicycleState BicycleStep(const BicycleState& s, double v_m_s, double steer_rad,
                                double wheelbase_m, double dt_s) {
  const double yaw_rate = v_m_s * std::tan(steer_rad) / wheelbase_m;
  const auto deriv = [&](const BicycleState& q) {
    return BicycleState{v_m_s * std::cos(q.yaw_rad), v_m_s * std::sin(q.yaw_rad), yaw_rate};
  };
  const auto add = [](const BicycleState& a, const BicycleState& d, double h) {
    return BicycleState{a.x_m + h * d.x_m, a.y_m + h * d.y_m, a.yaw_rad + h * d.yaw_rad};
  };
  const BicycleState k1 = deriv(s);
  const BicycleState k2 = deriv(add(s, k1, dt_s / 2.0));
  const BicycleState k3 = deriv(add(s, k2, dt_s / 2.0));
  const BicycleState k4 = deriv(add(s, k3, dt_s));
  return BicycleState{
      s.x_m + dt_s / 6.0 * (k1.x_m + 2.0 * k2.x_m + 2.0 * k3.x_m + k4.x_m),
      s.y_m + dt_s / 6.0 * (k1.y_m + 2.0 * k2.y_m + 2.0 * k3.y_m + k4.y_m),
      s.yaw_rad + dt_s / 6.0 * (k1.yaw_rad + 2.0 * k2.yaw_rad + 2.0 * k3.yaw_rad + k4.yaw_rad)};
}

}  // namespace ehsteer::guidance::testing
