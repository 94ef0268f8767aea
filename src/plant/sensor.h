// Steered-wheel angle sensor: the HIL rig's 0-300 mm potentiometer on the cylinder, read by an
// ADC, converted to the virtual steered-wheel angle through the stroke-to-angle curve.
//
// Inputs : true stroke [m], time.  Output: measured angle [deg], held between samples.
//   x_q   = round((x + span/2) / q) * q - span/2,    q = span / (2^bits - 1)   (quantisation)
//   angle = asin(x_q / R_arm) + n,  n ~ N(0, sigma) (seeded; electrical noise)
// Sampled every sample_period_s; between samples the last value is held.
#pragma once

#include <random>

#include "common/time.h"
#include "plant/geometry.h"

namespace ehsteer::plant {

struct WheelAngleSensorParams {
  double span_m = 0.300;
  int adc_bits = 12;
  double noise_std_deg = 0.01;
  double sample_period_s = 0.01;
  unsigned seed = 1;
  void Validate() const;
};

class WheelAngleSensor {
 public:
  WheelAngleSensor(const WheelAngleSensorParams& params, const SteeringGeometryParams& geometry);
  /// Returns true when a new sample was taken at `now`. Inline: the plant calls it every step,
  /// and samples one step in fifty.
  bool Step(double stroke_m, TimeNs now) {
    if (now < next_sample_) return false;
    Sample(stroke_m, now);
    return true;
  }
  double measured_deg() const { return measured_deg_; }

 private:
  void Sample(double stroke_m, TimeNs now);
  WheelAngleSensorParams params_;
  SteeringGeometryParams geometry_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_;
  TimeNs period_ns_;
  TimeNs next_sample_ = 0;
  double measured_deg_ = 0.0;
};

}  // namespace ehsteer::plant
