// Internal to the message codecs of can/ (the *_messages.cc files): the raw-value scaling,
// clamping and byte-order helpers every codec uses, with the special codes of NMEA 2000 and
// ISO 11783 (contract: can/messages.h). Not for use outside can/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "can/frame.h"
#include "can/j1939.h"
#include "can/message_types.h"
#include "common/units.h"

namespace ehsteer::can::codec {

// NMEA 2000 special codes sit at the top of a field: NA = max, and the two below it are kept
// free as well (see the header), so the largest value a clamp may produce is max - 3.
constexpr std::int64_t kN2kU16Na = 0xFFFF;
constexpr std::int64_t kN2kU16Max = 0xFFFC;
constexpr std::int64_t kN2kI16Na = 0x7FFF;
constexpr std::int64_t kN2kI16Max = 0x7FFC;
constexpr std::int64_t kN2kI16Min = -0x8000;
constexpr std::int64_t kN2kI32Na = 0x7FFFFFFF;
constexpr std::int64_t kN2kI32Max = 0x7FFFFFFC;
constexpr std::int64_t kJ1939U16Max = 0xFAFF;
constexpr std::int64_t kJ1939U16Na = 0xFFFF;
constexpr std::int64_t kJ1939U8Na = 0xFF;

constexpr double kTwoPi = 2.0 * kPi;
// Raw heading that equals 2 pi after rounding; it is the same direction as raw 0.
constexpr std::int64_t kHeadingRawFullTurn = 62832;

/// round((value - offset) / resolution) clamped to [lo, hi]; NaN gives nan_raw. Comparing
/// before the integer conversion keeps infinities and huge values away from undefined casts.
inline std::int64_t ToRaw(double value, double resolution, double offset, std::int64_t lo, std::int64_t hi,
                   std::int64_t nan_raw) {
  if (std::isnan(value)) return nan_raw;
  const double scaled = (value - offset) / resolution;
  if (scaled <= static_cast<double>(lo)) return lo;
  if (scaled >= static_cast<double>(hi)) return hi;
  return std::clamp<std::int64_t>(std::llround(scaled), lo, hi);
}

inline std::int64_t OptionalToRaw(const std::optional<double>& value, double resolution, double offset,
                           std::int64_t lo, std::int64_t hi, std::int64_t na_raw) {
  return value ? ToRaw(*value, resolution, offset, lo, hi, na_raw) : na_raw;
}

inline double FromRaw(std::int64_t raw, double resolution, double offset) {
  return static_cast<double>(raw) * resolution + offset;
}

inline std::optional<double> OptionalFromRaw(std::int64_t raw, std::int64_t max_valid, double resolution,
                                      double offset) {
  if (raw > max_valid) return std::nullopt;
  return FromRaw(raw, resolution, offset);
}

/// A value that does not fit `width` bits becomes the field's all-ones instead of wrapping.
inline std::uint8_t FitBits(unsigned value, unsigned width) {
  const unsigned all_ones = (1u << width) - 1u;
  return static_cast<std::uint8_t>(std::min(value, all_ones));
}

template <typename E>
unsigned Raw(E e) {
  return static_cast<unsigned>(e);
}

inline void PutU16(Frame& f, int index, std::int64_t raw) {
  const auto v = static_cast<std::uint16_t>(raw);
  f.data[index] = static_cast<std::uint8_t>(v & 0xFF);
  f.data[index + 1] = static_cast<std::uint8_t>(v >> 8);
}

inline void PutU32(Frame& f, int index, std::int64_t raw) {
  const auto v = static_cast<std::uint32_t>(raw);
  for (int i = 0; i < 4; ++i) f.data[index + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline std::uint16_t GetU16(const Frame& f, int index) {
  return static_cast<std::uint16_t>(f.data[index] | (f.data[index + 1] << 8));
}

inline std::int16_t GetI16(const Frame& f, int index) {
  return static_cast<std::int16_t>(GetU16(f, index));
}

inline std::int32_t GetI32(const Frame& f, int index) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(f.data[index + i]) << (8 * i);
  return static_cast<std::int32_t>(v);
}

inline Frame MakeExtended(std::uint8_t priority, std::uint32_t pgn, std::uint8_t source,
                   std::uint8_t destination, std::uint8_t dlc) {
  Frame f;
  f.id = ComposeId(priority, pgn, source, destination);
  f.extended = true;
  f.dlc = dlc;
  return f;
}

inline Frame MakeStandard(std::uint32_t id, std::uint8_t dlc) {
  Frame f;
  f.id = id;
  f.extended = false;
  f.dlc = dlc;
  return f;
}

template <typename T>
DecodeResult<T> Reject(const char* reason) {
  DecodeResult<T> r;
  r.ok = false;
  r.reason = reason;
  return r;
}

template <typename T>
DecodeResult<T> Accept(const T& value) {
  DecodeResult<T> r;
  r.ok = true;
  r.value = value;
  return r;
}

inline const char* CheckDlc(const Frame& f, std::uint8_t min_dlc) {
  if (f.dlc > 8) return "DLC above 8";
  if (f.dlc < min_dlc) return "DLC shorter than the message layout";
  return nullptr;
}

/// nullptr when `f` is a 29-bit frame of `pgn` (any destination) with at least `min_dlc` bytes.
inline const char* CheckExtended(const Frame& f, std::uint32_t pgn, std::uint8_t min_dlc) {
  if (!f.extended) return "not a 29-bit frame";
  if (f.id > kExtendedIdMask) return "identifier wider than 29 bits";
  if (PgnOf(f.id) != pgn) return "wrong PGN";
  return CheckDlc(f, min_dlc);
}

/// Same for a range of PGNs [first, first + count), used by the per-valve messages.
inline const char* CheckExtendedRange(const Frame& f, std::uint32_t first, std::uint32_t count,
                               std::uint8_t min_dlc) {
  if (!f.extended) return "not a 29-bit frame";
  if (f.id > kExtendedIdMask) return "identifier wider than 29 bits";
  const std::uint32_t pgn = PgnOf(f.id);
  if (pgn < first || pgn >= first + count) return "wrong PGN";
  return CheckDlc(f, min_dlc);
}

inline const char* CheckStandard(const Frame& f, std::uint32_t id, std::uint8_t min_dlc) {
  if (f.extended) return "not an 11-bit frame";
  if (f.id != id) return "wrong identifier";
  return CheckDlc(f, min_dlc);
}


inline std::optional<double> Negate(const std::optional<double>& v) {
  if (!v) return std::nullopt;
  return 0.0 - *v;
}

}  // namespace ehsteer::can::codec
