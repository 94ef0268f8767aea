// Wanted direction of motion of a (possibly noisy) target, for the static-friction impulse
// (docs/system.md 6). The thesis rule takes the sign of the filtered target rate with a fixed
// +-0.05 deg/s band of "no direction"; on a GNSS-noisy path target that sign flips on every
// fix and re-arms the impulse each time. This detector is a position hysteresis whose band is
// scaled to the target's noise:
//
// Inputs : target angle x [deg], dt [s].
// Output : direction d in {-1, 0, +1} (0 until the target first moves by the band), changed flag.
// Equations:
//   noise:     D2 = x_k - 2 x_{k-1} + x_{k-2} (the second difference: a smooth target's is
//              ~ x'' dt^2, almost 0; a noisy one's is the noise itself); over the steps where
//              D2 != 0:  sigma += dt / (dt + T_n) * (|D2| - sigma)
//   band:      h = max(h_min, k_n * sigma)
//   direction: d = +1: x_e = max(x_e, x); d turns -1 when x < x_e - h (x_e = x)
//              d = -1: x_e = min(x_e, x); d turns +1 when x > x_e + h (x_e = x)
//              d =  0: turns +-1 when |x - x_0| > h
//   (the target must move back from its extreme by the whole band: noise smaller than
//    k_n sigma cannot flip it; a clean sine is detected h / (A w^2)^(1/2)-ish after its peak)
// Update is pure: no allocation, no I/O, no clock.
#pragma once

namespace ehsteer::control {

struct DirectionDetectorParams {
  double min_band_deg = 0.01;    ///< h_min: the band on a clean target (the 0.01 deg CAN resolution)
  double noise_factor = 4.0;     ///< k_n: band in mean absolute second differences
  double noise_time_s = 1.0;     ///< T_n: averaging time of the noise estimate

  /// `prefix` names the keys in errors (e.g. "controller.direction").
  void Validate(const char* prefix) const;
};

class DirectionDetector {
 public:
  explicit DirectionDetector(const DirectionDetectorParams& params) : params_(params) {}
  /// Returns the direction after this step; `changed()` says whether it changed in it.
  int Update(double target_deg, double dt_s);
  void Reset();
  int direction() const { return direction_; }
  bool changed() const { return changed_; }
  double noise_deg() const { return noise_; }
  double band_deg() const;

 private:
  DirectionDetectorParams params_;
  int samples_ = 0;
  double x1_ = 0.0, x2_ = 0.0;  ///< the last two targets
  double extreme_ = 0.0;
  double noise_ = 0.0;
  int direction_ = 0;
  bool changed_ = false;
};

}  // namespace ehsteer::control
