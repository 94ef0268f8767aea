#include "guidance/delay_compensated.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace ehsteer::guidance {
namespace {

/// Below this |k d| an arc is integrated as a line (error ~ (k d)^2 d / 6, under 1e-13 m).
constexpr double kMinTurn = 1e-9;
/// The longest horizon accepted: the history holds 6.4 s at 10 Hz; a loop slower than this is
/// not one the prediction can rescue.
constexpr double kMaxPredictionS = 3.0;

}  // namespace

void DelayCompensatedParams::Validate() const {
  chained.Validate();
  RequireInRange("tracker.prediction_s", prediction_s, 0.0, kMaxPredictionS);
  RequireInRange("tracker.max_bandwidth_rad_s", max_bandwidth_rad_per_s, 0.0, 100.0);
}

Gains ScheduledGains(const DelayCompensatedParams& p, double speed_m_s) {
  const double w = std::sqrt(p.chained.kp_per_m2);
  const double zeta = p.chained.kd_per_m / (2.0 * w);
  double w_eff = w;
  const double v = std::abs(speed_m_s);
  if (p.max_bandwidth_rad_per_s > 0.0 && w * v > p.max_bandwidth_rad_per_s) {
    w_eff = p.max_bandwidth_rad_per_s / v;
  }
  return {w_eff * w_eff, 2.0 * zeta * w_eff};
}

void SteerHistory::Push(double t_s, double steer_rad) {
  if (size_ > 0 && t_s < TimeAt(size_ - 1)) Clear();
  if (size_ == kHistoryCapacity) {
    head_ = (head_ + 1) % kHistoryCapacity;
    --size_;
  }
  const std::size_t i = (head_ + size_) % kHistoryCapacity;
  times_[i] = t_s;
  steers_[i] = steer_rad;
  ++size_;
}

double SteerHistory::At(double t_s) const {
  for (std::size_t n = size_; n > 0; --n) {
    if (TimeAt(n - 1) <= t_s) return SteerAt(n - 1);
  }
  return 0.0;
}

Pose2 ArcStep(const Pose2& p, double steer_rad, double wheelbase_m, double distance_m) {
  const double k = std::tan(steer_rad) / wheelbase_m;
  const double turn = k * distance_m;
  Pose2 q;
  q.yaw_rad = p.yaw_rad + turn;
  if (std::abs(turn) < kMinTurn) {
    q.x_m = p.x_m + distance_m * std::cos(p.yaw_rad);
    q.y_m = p.y_m + distance_m * std::sin(p.yaw_rad);
  } else {
    q.x_m = p.x_m + (std::sin(q.yaw_rad) - std::sin(p.yaw_rad)) / k;
    q.y_m = p.y_m - (std::cos(q.yaw_rad) - std::cos(p.yaw_rad)) / k;
  }
  return q;
}

Pose2 PredictPose(const Pose2& now, double speed_m_s, double wheelbase_m, const SteerHistory& history,
                  double t_s, double horizon_s) {
  if (!(horizon_s > 0.0)) return now;
  // Command time runs over [t - horizon, t]; the vehicle time is that plus the horizon.
  const double from = t_s - horizon_s;
  Pose2 p = now;
  double tau = from;
  double steer = history.At(from);
  for (std::size_t i = 0; i < history.size(); ++i) {
    const double ti = history.TimeAt(i);
    if (ti <= from) continue;
    if (ti > t_s) break;
    p = ArcStep(p, steer, wheelbase_m, speed_m_s * (ti - tau));
    tau = ti;
    steer = history.SteerAt(i);
  }
  return ArcStep(p, steer, wheelbase_m, speed_m_s * (t_s - tau));
}

CrabEstimator::CrabEstimator(double window_s) : window_s_(window_s) {
  RequireInRange("tracker.crab_window_s", window_s, 0.1, 5.0);
}

void CrabEstimator::Push(double t_s, const Pose2& q) {
  if (!std::isfinite(t_s) || !std::isfinite(q.x_m) || !std::isfinite(q.y_m) || !std::isfinite(q.yaw_rad)) return;
  if (size_ > 0 && t_s < t_[(head_ + size_ - 1) % kCapacity]) size_ = 0;  // a restarted clock
  if (size_ == kCapacity) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  const std::size_t n = (head_ + size_) % kCapacity;
  t_[n] = t_s;
  p_[n] = q;
  ++size_;
  while (size_ > 1 && t_[(head_ + 1) % kCapacity] <= t_s - window_s_) {  // keep one sample at or before the window
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  // The track's increments in the body frame of each step's mean heading: a rear axle that does
  // not slide moves only along its heading, whatever the curvature, so the lateral sum is slip.
  double along = 0.0, across = 0.0;
  for (std::size_t i = 1; i < size_; ++i) {
    const Pose2& a = p_[(head_ + i - 1) % kCapacity];
    const Pose2& b = p_[(head_ + i) % kCapacity];
    const double mid = a.yaw_rad + 0.5 * std::remainder(b.yaw_rad - a.yaw_rad, 2.0 * std::numbers::pi);
    const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
    along += std::cos(mid) * dx + std::sin(mid) * dy;
    across += -std::sin(mid) * dx + std::cos(mid) * dy;
  }
  crab_rad_ = size_ < 2 || std::hypot(along, across) < kMinChordM ? 0.0 : std::atan2(across, along);
}

DelayCompensatedTracker::DelayCompensatedTracker(const DelayCompensatedParams& params)
    : params_((params.Validate(), params)), chained_(params.chained) {}

DelayCompensatedOutputs DelayCompensatedTracker::Step(const Path& path, const Pose2& pose, double speed_m_s,
                                                      double t_s, double hint_s_m) {
  DelayCompensatedOutputs r;
  if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.yaw_rad) ||
      !std::isfinite(speed_m_s) || !std::isfinite(t_s)) {
    r.out.status = TrackerStatus::kNonFiniteInput;
    return r;
  }
  r.predicted = PredictPose(pose, speed_m_s, params_.chained.wheelbase_m, history_, t_s, params_.prediction_s);
  // The prediction moves the pose at most v tau along the path: search around that.
  const double hint = std::isfinite(hint_s_m) ? hint_s_m + speed_m_s * params_.prediction_s : hint_s_m;
  r.projection = path.Project(r.predicted.x_m, r.predicted.y_m, r.predicted.yaw_rad, hint);
  r.gains = ScheduledGains(params_, speed_m_s);
  r.out = chained_.Step({r.projection.lateral_m, r.projection.heading_error_rad,
                         r.projection.point.curvature_per_m, r.projection.point.dcurvature_ds},
                        r.gains.kp_per_m2, r.gains.kd_per_m);
  history_.Push(t_s, r.out.steer_rad);
  return r;
}

}  // namespace ehsteer::guidance
