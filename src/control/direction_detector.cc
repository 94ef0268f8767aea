#include "control/direction_detector.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace ehsteer::control {

namespace {
constexpr double kNoChangeDeg = 1e-9;  // a second difference below this is no sample of noise
}

void DirectionDetectorParams::Validate(const char* prefix) const {
  const std::string p(prefix);
  RequireInRange(p + "_min_band_deg", min_band_deg, 0.0, 10.0);
  RequireInRange(p + "_noise_factor", noise_factor, 0.0, 100.0);
  RequireInRange(p + "_noise_time_s", noise_time_s, 0.01, 100.0);
}

void DirectionDetector::Reset() {
  samples_ = 0;
  noise_ = 0.0;
  direction_ = 0;
  changed_ = false;
}

double DirectionDetector::band_deg() const { return std::max(params_.min_band_deg, params_.noise_factor * noise_); }

int DirectionDetector::Update(double x, double dt_s) {
  changed_ = false;
  if (!std::isfinite(x) || !(dt_s > 0.0)) return direction_;
  if (samples_ == 0) extreme_ = x;
  if (samples_ >= 2) {
    const double d2 = std::fabs(x - 2.0 * x1_ + x2_);
    if (d2 > kNoChangeDeg) noise_ += dt_s / (dt_s + params_.noise_time_s) * (d2 - noise_);
  }
  samples_ = std::min(samples_ + 1, 2);
  x2_ = x1_;
  x1_ = x;
  const double h = band_deg();
  int d = direction_;
  if (direction_ > 0) {
    extreme_ = std::max(extreme_, x);
    if (x < extreme_ - h) d = -1;
  } else if (direction_ < 0) {
    extreme_ = std::min(extreme_, x);
    if (x > extreme_ + h) d = 1;
  } else if (std::fabs(x - extreme_) > h) {
    d = x > extreme_ ? 1 : -1;
  }
  if (d != direction_) extreme_ = x;
  changed_ = d != direction_;
  direction_ = d;
  return direction_;
}

}  // namespace ehsteer::control
