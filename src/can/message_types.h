// What every message codec of can/ shares (the contract is in can/messages.h, the umbrella
// header of the message families): the decoder's result and the J1939 two-bit state.
#pragma once

#include <cstdint>

namespace ehsteer::can {

/// Outcome of a decoder: `value` is meaningful only when `ok`; `reason` is a static string.
template <typename T>
struct DecodeResult {
  bool ok = false;
  T value{};
  const char* reason = "";

  explicit operator bool() const { return ok; }
};

/// The ubiquitous J1939 two-bit state: 00 no/off/not ready, 01 yes/on/ready, 10 error, 11 NA.
enum class TwoBitStatus : std::uint8_t { kNo = 0, kYes = 1, kError = 2, kNotAvailable = 3 };

}  // namespace ehsteer::can
