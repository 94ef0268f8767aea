// Error tiers (STYLE.md 6):
//  - ConfigError: bad configuration or user input. Thrown at construction / load time only,
//    with a message naming the field (and the file, where there is one) and the value.
//  - EHSTEER_CHECK: a broken invariant; stops loudly (std::logic_error) - a bug, not input.
//  - The per-tick path never throws; it returns a status and takes the safe action.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace ehsteer {

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& message) : std::runtime_error(message) {}
};

/// `text` with every control character (bytes 0x00-0x1F, 0x7F) written as \n, \t, \r or \xNN,
/// so user text echoed in a message cannot drive the terminal (escape sequences) or forge lines.
std::string Printable(std::string_view text);

/// Throws ConfigError("<field> = <value>: <why>"), field and value made Printable.
[[noreturn]] void ThrowConfigError(std::string_view field, std::string_view value,
                                   std::string_view why);

/// Validation helpers for Params structs; each throws ConfigError naming the field.
void RequireFinite(std::string_view field, double value);
void RequirePositive(std::string_view field, double value);
void RequireNonNegative(std::string_view field, double value);
void RequireInRange(std::string_view field, double value, double lo, double hi);

[[noreturn]] void FailCheck(const char* expr, const char* file, int line);

}  // namespace ehsteer

#define EHSTEER_CHECK(expr) \
  ((expr) ? static_cast<void>(0) : ::ehsteer::FailCheck(#expr, __FILE__, __LINE__))
