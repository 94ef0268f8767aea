// Simulated and real time as integer nanoseconds.
//
// Time is never accumulated as a double: a run advances an integer tick count, and every
// clock in the system (simulated or monotonic) is expressed in TimeNs. Conversions to seconds
// happen only at the edges (metrics, outputs, physics step sizes).
//
// Conversions are checked: TimeNs holds +-9.22e9 s, and a double outside +-kMaxTimeS (or NaN)
// has no TimeNs. FromSeconds / FromMs treat such a value as a broken invariant (EHSTEER_CHECK:
// the caller validated its input first); SecondsToNs is the one for user input and throws
// ConfigError naming the field and the value.
#pragma once

#include <cmath>
#include <cstdint>
#include <string_view>

#include "common/error.h"

namespace ehsteer {

using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerUs = 1'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kNsPerS = 1'000'000'000;
/// Largest |seconds| converted (TimeNs overflows at 9.223e9 s); leaves room to add offsets.
inline constexpr double kMaxTimeS = 9.0e9;

constexpr double ToSeconds(TimeNs t) { return static_cast<double>(t) / 1e9; }
/// True when `s` seconds has a TimeNs (finite and within +-kMaxTimeS).
constexpr bool FitsTimeNs(double s) { return s >= -kMaxTimeS && s <= kMaxTimeS; }
constexpr TimeNs FromSeconds(double s) {
  EHSTEER_CHECK(FitsTimeNs(s));
  return static_cast<TimeNs>(s * 1e9 + (s >= 0.0 ? 0.5 : -0.5));
}
constexpr TimeNs FromMs(double ms) { return FromSeconds(ms * 1e-3); }
/// User-given seconds: ConfigError "<field> = <s>: ..." when not finite or beyond +-kMaxTimeS.
inline TimeNs SecondsToNs(std::string_view field, double s) {
  if (!FitsTimeNs(s)) {
    ThrowConfigError(field, fmt::format("{}", s),
                     fmt::format("must be a finite time within +-{:g} s", kMaxTimeS));
  }
  return FromSeconds(s);
}

}  // namespace ehsteer
