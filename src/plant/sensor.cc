#include "plant/sensor.h"

#include <cmath>

#include "common/error.h"

namespace ehsteer::plant {

void WheelAngleSensorParams::Validate() const {
  RequirePositive("sensor.span_m", span_m);
  if (adc_bits < 4 || adc_bits > 24) {
    ThrowConfigError("sensor.adc_bits", fmt::format("{}", adc_bits), "must be in [4, 24]");
  }
  RequireNonNegative("sensor.noise_std_deg", noise_std_deg);
  RequireInRange("sensor.sample_period_s", sample_period_s, 1e-4, 1.0);
}

WheelAngleSensor::WheelAngleSensor(const WheelAngleSensorParams& params,
                                   const SteeringGeometryParams& geometry)
    : params_(params),
      geometry_(geometry),
      rng_(params.seed),
      noise_(0.0, params.noise_std_deg > 0.0 ? params.noise_std_deg : 1.0),
      period_ns_(FromSeconds(params.sample_period_s)) {
  params_.Validate();
}

void WheelAngleSensor::Sample(double stroke_m, TimeNs now) {
  next_sample_ = now + period_ns_;
  const double q = params_.span_m / (std::ldexp(1.0, params_.adc_bits) - 1.0);
  const double half = 0.5 * params_.span_m;
  const double xq = std::round((stroke_m + half) / q) * q - half;
  const double noise = params_.noise_std_deg > 0.0 ? noise_(rng_) : 0.0;
  measured_deg_ = StrokeToAngleDeg(geometry_, xq) + noise;
}

}  // namespace ehsteer::plant
