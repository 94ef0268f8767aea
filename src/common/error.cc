#include "common/error.h"

#include <cmath>

namespace ehsteer {

std::string Printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7F) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += c;
    }
  }
  return out;
}

void ThrowConfigError(std::string_view field, std::string_view value, std::string_view why) {
  throw ConfigError(fmt::format("{} = {}: {}", Printable(field), Printable(value), why));
}

void RequireFinite(std::string_view field, double value) {
  if (!std::isfinite(value)) ThrowConfigError(field, fmt::format("{}", value), "must be finite");
}

void RequirePositive(std::string_view field, double value) {
  RequireFinite(field, value);
  if (!(value > 0.0)) ThrowConfigError(field, fmt::format("{}", value), "must be > 0");
}

void RequireNonNegative(std::string_view field, double value) {
  RequireFinite(field, value);
  if (value < 0.0) ThrowConfigError(field, fmt::format("{}", value), "must be >= 0");
}

void RequireInRange(std::string_view field, double value, double lo, double hi) {
  RequireFinite(field, value);
  if (value < lo || value > hi) {
    ThrowConfigError(field, fmt::format("{}", value), fmt::format("must be in [{}, {}]", lo, hi));
  }
}

void FailCheck(const char* expr, const char* file, int line) {
  throw std::logic_error(fmt::format("invariant violated: {} ({}:{})", expr, file, line));
}

}  // namespace ehsteer
