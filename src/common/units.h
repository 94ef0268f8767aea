// Unit conversions used across the project. Internal quantities are SI unless a field name
// says otherwise (_deg, _lpm, _bar, _mm ...).
#pragma once

#include <cmath>
#include <numbers>

namespace ehsteer {

inline constexpr double kPi = std::numbers::pi;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }
/// The angle mapped to (-pi, pi] by remainder(a, 2 pi). An angle already inside comes back
/// unchanged without the call (remainder's quotient is 0 there, so it would return a exactly).
inline double WrapToPi(double a_rad) {
  if (std::fabs(a_rad) < kPi) return a_rad;
  const double a = std::remainder(a_rad, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}
constexpr double LpmToM3s(double lpm) { return lpm / 60'000.0; }
constexpr double M3sToLpm(double m3s) { return m3s * 60'000.0; }
constexpr double BarToPa(double bar) { return bar * 1e5; }
constexpr double PaToBar(double pa) { return pa * 1e-5; }
/// kgf/cm^2 as printed on hydraulic datasheets.
constexpr double KgfCm2ToPa(double kgf_cm2) { return kgf_cm2 * 98'066.5; }
constexpr double RpmToRadS(double rpm) { return rpm * 2.0 * kPi / 60.0; }

constexpr double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
constexpr double Sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

}  // namespace ehsteer
