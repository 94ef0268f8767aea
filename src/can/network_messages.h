// ISO 11783-5 network management: the NAME, Address Claimed (PGN 60928), Request (PGN 59904).
// Contract (units, signs, clamping, "not available" codes, rejections): can/messages.h.
#pragma once

#include <cstdint>

#include "can/frame.h"
#include "can/j1939.h"
#include "can/message_types.h"
#include "common/time.h"

namespace ehsteer::can {

// 10. Network management, ISO 11783-5. Address Claimed PGN 60928 (PF 0xEE, priority 6, DLC 8)
// carries the 64-bit NAME; a node that cannot claim sends it from kNullAddress. Request PGN
// 59904 (PF 0xEA, DLC 3) carries the requested PGN, LSB first.
inline constexpr std::uint32_t kAddressClaimedPgn = 60928;
inline constexpr std::uint8_t kAddressClaimedPriority = 6;
inline constexpr std::uint32_t kRequestPgn = 59904;
/// J1939-21 default for requests; the database gives none.
inline constexpr std::uint8_t kRequestPriority = 6;
inline constexpr std::uint8_t kRequestDlc = 3;
inline constexpr std::uint8_t kIndustryGroupAgricultural = 2;

/// The manufacturer code in every NAME of ours. 2045-2047 are the top of the 11-bit field,
/// which NMEA 2000 tools read as "reserved / error / not available" (no manufacturer); 2044 is
/// the highest value they show as a code. It is not assigned to any manufacturer in the public
/// lists we know of: a product must use the code SAE / NMEA assigned to its maker.
inline constexpr std::uint16_t kEhsteerManufacturerCode = 2044;

/// The NAME, field widths in bits in the comments. A lower encoded NAME wins a contention.
struct Name {
  std::uint32_t identity_number = 0;    ///< 21, bits 0-20
  std::uint16_t manufacturer_code = 0;  ///< 11, bits 21-31
  std::uint8_t ecu_instance = 0;        ///< 3, bits 32-34
  std::uint8_t function_instance = 0;   ///< 5, bits 35-39
  std::uint8_t function = 0;            ///< 8, bits 40-47
  /// Bit 48, reserved: ISO 11783-5 / J1939-81 send it as 0 (ValidateName refuses 1 in a NAME
  /// we configure); decoded as found so that a foreign NAME round-trips unchanged.
  bool reserved = false;
  std::uint8_t device_class = 0;                             ///< 7, bits 49-55
  std::uint8_t device_class_instance = 0;                    ///< 4, bits 56-59
  std::uint8_t industry_group = kIndustryGroupAgricultural;  ///< 3, bits 60-62
  bool self_configurable_address = false;                    ///< bit 63

  friend bool operator==(const Name&, const Name&) = default;
};

/// Throws ConfigError naming the first field that does not fit its width, or a set reserved
/// bit 48. Call it once when a node is configured; EncodeName then only CHECKs the widths.
void ValidateName(const Name& name);
std::uint64_t EncodeName(const Name& name);
Name DecodeName(std::uint64_t raw);
/// True when `a` wins an address contention against `b` (numerically lower NAME).
bool NameWins(const Name& a, const Name& b);

struct AddressClaimed {
  Name name;

  friend bool operator==(const AddressClaimed&, const AddressClaimed&) = default;
};
Frame Encode(const AddressClaimed& msg, std::uint8_t source,
             std::uint8_t destination = kGlobalAddress,
             std::uint8_t priority = kAddressClaimedPriority);
DecodeResult<AddressClaimed> DecodeAddressClaimed(const Frame& frame);

struct Request {
  std::uint32_t requested_pgn = kAddressClaimedPgn;  ///< 18 bits; wider is a bug (CHECK)

  friend bool operator==(const Request&, const Request&) = default;
};
Frame Encode(const Request& msg, std::uint8_t source, std::uint8_t destination = kGlobalAddress,
             std::uint8_t priority = kRequestPriority);
/// Also rejects a requested PGN wider than 18 bits.
DecodeResult<Request> DecodeRequest(const Frame& frame);

}  // namespace ehsteer::can
