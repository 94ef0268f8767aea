// Test-signal targets of the thesis (docs/system.md 10): a step or a sinusoid of the steered angle.
//   constant: theta(t) = offset
//   step    : theta(t) = offset + amplitude * [t >= start]
//   sine    : theta(t) = offset + amplitude * sin(2 pi f (t - start)) for t >= start
#pragma once

namespace ehsteer::sim {

enum class TargetKind { kConstant, kStep, kSine };

struct TargetProfile {
  TargetKind kind = TargetKind::kSine;
  double amplitude_deg = 5.0;
  double frequency_hz = 0.25;
  double start_s = 1.0;
  double offset_deg = 0.0;

  void Validate() const;
  double At(double t_s) const;
  /// Largest |d theta / dt| of the profile [deg/s] (0 for a step or constant).
  double PeakRateDegS() const;
};

}  // namespace ehsteer::sim
