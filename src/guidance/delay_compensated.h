// Delay-compensated chained-form law with speed-scheduled gains (issue 12 section 2; docs/system.md 9).
//
// The steering loop delivers a commanded angle late: the steered angle follows the target about
// tau behind (docs/system.md 6: the sine lag of the closed loop, what `identify deadtime` measures as
// tau_DT). A steer computed now therefore acts on the state at t + tau. The law
//   1. predicts the rear-axle pose at t + tau with the kinematic bicycle (no slip),
//        x' = v cos(psi),  y' = v sin(psi),  psi' = v tan(delta) / L,
//      driven by the commands already sent over [t - tau, t] (they are what the wheels do until
//      the new command arrives: delta(t + u) ~ delta_cmd(t + u - tau), u in [0, tau]). The
//      commands are piecewise constant, so each piece is an exact circular arc:
//        k = tan(delta)/L, d = v h:  psi1 = psi0 + k d,
//        x1 = x0 + (sin psi1 - sin psi0)/k,  y1 = y0 - (cos psi1 - cos psi0)/k   (k -> 0: a line);
//   2. projects the predicted pose on the path (Path::Project, hinted) and applies the chained
//      form (chained_form.h) to the predicted y, heading error, c and dc/ds;
//   3. with speed-scheduled gains. The chained form fixes the error dynamics per metre,
//      y'' + Kd y' + Kp y = 0 (w = sqrt(Kp) rad/m, zeta = Kd / (2 w)), i.e. a natural frequency
//      w v in time; what is left of the actuator's lag after the prediction limits that:
//        w_eff = min(w, max_bandwidth / |v|),  Kp_eff = w_eff^2,  Kd_eff = 2 zeta w_eff
//      (zeta kept; max_bandwidth = 0: no schedule, the gains as given at every speed).
// Crab (optional, CrabEstimator): on loose soil the rear axle slides sideways, so it moves along
//   the course yaw + beta, not along its heading, and the chained form then settles at
//   y = -(Kd / Kp) tan(beta) instead of 0. The estimator takes the rear axle's measured track over
//   the last window T and splits each step (pose k-1 -> k) along and across the step's mean
//   heading psi_m = (psi_{k-1} + psi_k) / 2; without slip the rear axle moves only along its
//   heading, whatever the curvature, so
//        beta = atan2( sum(-sin psi_m dx + cos psi_m dy), sum(cos psi_m dx + sin psi_m dy) ),
//   0 while the track is under 0.2 m; the law is then given the course pose (yaw + beta): its
//   heading error becomes th + beta and the prediction moves along the course.
// Inputs : rear-axle pose (x, y [m], yaw [rad], local ENU), speed v [m/s], time t [s], path.
// Output : steer angle [rad] (+ left), clamped; status as the chained form's. Each Step records
//          its own output in the command history (fixed capacity, kHistoryCapacity entries: at
//          the tracker's 10 Hz that is 6.4 s, far beyond any horizon allowed).
// Step allocates nothing, does no I/O and reads no clock; non-finite inputs give 0 steer and
// kNonFiniteInput, and are not recorded.
#pragma once

#include <array>
#include <cstddef>

#include "guidance/chained_form.h"
#include "guidance/path.h"

namespace ehsteer::guidance {

struct DelayCompensatedParams {
  ChainedFormParams chained;            ///< Kp, Kd (the low-speed gains), wheelbase, steer limit
  double prediction_s = 0.4;            ///< tau: the steering loop's delay (0: no prediction)
  double max_bandwidth_rad_per_s = 0.0; ///< w v limit of the schedule (0: no schedule)

  void Validate() const;  ///< ConfigError naming tracker.prediction_s / tracker.max_bandwidth_rad_s
};

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct Gains {
  double kp_per_m2 = 0.0;
  double kd_per_m = 0.0;
};

/// The scheduled gains at speed v (equation 3 above).
Gains ScheduledGains(const DelayCompensatedParams& p, double speed_m_s);

/// Commands in force over time, newest last; a fixed ring (no allocation).
class SteerHistory {
 public:
  static constexpr std::size_t kHistoryCapacity = 64;
  /// Records `steer_rad` as in force from `t_s` on. Times must not decrease (an earlier time
  /// clears the history first: a restarted clock).
  void Push(double t_s, double steer_rad);
  /// The command in force at t (the newest pushed at or before t); 0 before the first.
  double At(double t_s) const;
  std::size_t size() const { return size_; }
  /// i-th entry from the oldest (i < size()).
  double TimeAt(std::size_t i) const { return times_[(head_ + i) % kHistoryCapacity]; }
  double SteerAt(std::size_t i) const { return steers_[(head_ + i) % kHistoryCapacity]; }
  void Clear() { size_ = 0; head_ = 0; }

 private:
  std::array<double, kHistoryCapacity> times_{};
  std::array<double, kHistoryCapacity> steers_{};
  std::size_t head_ = 0;  ///< index of the oldest
  std::size_t size_ = 0;
};

/// One exact arc of the bicycle: steer held, distance d = v h travelled (d may be 0).
Pose2 ArcStep(const Pose2& p, double steer_rad, double wheelbase_m, double distance_m);

/// The pose at t + horizon, driven by the commands of `history` over [t - horizon, t] shifted by
/// the horizon (equation 1 above). horizon <= 0: the pose unchanged.
Pose2 PredictPose(const Pose2& now, double speed_m_s, double wheelbase_m, const SteerHistory& history,
                  double t_s, double horizon_s);

/// The crab angle of the rear axle from its measured track (equation above); fixed ring.
class CrabEstimator {
 public:
  static constexpr std::size_t kCapacity = 64;
  static constexpr double kMinChordM = 0.2;
  explicit CrabEstimator(double window_s);  ///< ConfigError naming tracker.crab_window_s
  void Push(double t_s, const Pose2& rear_axle);
  /// beta [rad] over the newest window; 0 without a long enough track.
  double crab_rad() const { return crab_rad_; }

 private:
  double window_s_;
  std::array<double, kCapacity> t_{};
  std::array<Pose2, kCapacity> p_{};
  std::size_t head_ = 0, size_ = 0;
  double crab_rad_ = 0.0;
};

struct DelayCompensatedOutputs {
  TrackerOutputs out;
  Pose2 predicted;
  Projection projection;  ///< of the predicted pose
  Gains gains;
};

class DelayCompensatedTracker {
 public:
  explicit DelayCompensatedTracker(const DelayCompensatedParams& params);
  /// One law step at time t (equations 1-3), recording its output. `hint_s_m`: the abscissa
  /// near which to project the predicted pose (the current pose's projection).
  DelayCompensatedOutputs Step(const Path& path, const Pose2& pose, double speed_m_s, double t_s,
                               double hint_s_m);
  const DelayCompensatedParams& params() const { return params_; }
  const SteerHistory& history() const { return history_; }

 private:
  DelayCompensatedParams params_;
  ChainedFormTracker chained_;
  SteerHistory history_;
};

}  // namespace ehsteer::guidance
