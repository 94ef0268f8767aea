#include "can/network_messages.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "can/message_codec.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::can {

using namespace codec;

namespace {

struct NameField {
  const char* field;
  std::uint64_t value;
  unsigned width;
};

std::array<NameField, 8> NameFields(const Name& n) {
  return {{{"identity_number", n.identity_number, 21},
           {"manufacturer_code", n.manufacturer_code, 11},
           {"ecu_instance", n.ecu_instance, 3},
           {"function_instance", n.function_instance, 5},
           {"function", n.function, 8},
           {"device_class", n.device_class, 7},
           {"device_class_instance", n.device_class_instance, 4},
           {"industry_group", n.industry_group, 3}}};
}

}  // namespace

void ValidateName(const Name& name) {
  for (const NameField& f : NameFields(name)) {
    if (f.value >= (std::uint64_t{1} << f.width)) {
      ThrowConfigError(std::string("name.") + f.field, std::to_string(f.value),
                       "does not fit the NAME field of " + std::to_string(f.width) + " bits");
    }
  }
  if (name.reserved) ThrowConfigError("name.reserved", "1", "bit 48 is reserved and must be 0");
}

std::uint64_t EncodeName(const Name& n) {
  for (const NameField& f : NameFields(n)) EHSTEER_CHECK(f.value < (std::uint64_t{1} << f.width));
  return std::uint64_t{n.identity_number} | std::uint64_t{n.manufacturer_code} << 21 |
         std::uint64_t{n.ecu_instance} << 32 | std::uint64_t{n.function_instance} << 35 |
         std::uint64_t{n.function} << 40 | std::uint64_t{n.reserved} << 48 |
         std::uint64_t{n.device_class} << 49 | std::uint64_t{n.device_class_instance} << 56 |
         std::uint64_t{n.industry_group} << 60 | std::uint64_t{n.self_configurable_address} << 63;
}

Name DecodeName(std::uint64_t raw) {
  const auto bits = [raw](unsigned lsb, unsigned width) {
    return (raw >> lsb) & ((std::uint64_t{1} << width) - 1);
  };
  Name n;
  n.identity_number = static_cast<std::uint32_t>(bits(0, 21));
  n.manufacturer_code = static_cast<std::uint16_t>(bits(21, 11));
  n.ecu_instance = static_cast<std::uint8_t>(bits(32, 3));
  n.function_instance = static_cast<std::uint8_t>(bits(35, 5));
  n.function = static_cast<std::uint8_t>(bits(40, 8));
  n.reserved = bits(48, 1) != 0;
  n.device_class = static_cast<std::uint8_t>(bits(49, 7));
  n.device_class_instance = static_cast<std::uint8_t>(bits(56, 4));
  n.industry_group = static_cast<std::uint8_t>(bits(60, 3));
  n.self_configurable_address = bits(63, 1) != 0;
  return n;
}

bool NameWins(const Name& a, const Name& b) { return EncodeName(a) < EncodeName(b); }

Frame Encode(const AddressClaimed& msg, std::uint8_t source, std::uint8_t destination,
             std::uint8_t priority) {
  Frame f = MakeExtended(priority, kAddressClaimedPgn, source, destination, 8);
  const std::uint64_t raw = EncodeName(msg.name);
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(raw >> (8 * i));
  return f;
}

DecodeResult<AddressClaimed> DecodeAddressClaimed(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kAddressClaimedPgn, 8)) {
    return Reject<AddressClaimed>(why);
  }
  std::uint64_t raw = 0;
  for (int i = 0; i < 8; ++i) raw |= std::uint64_t{frame.data[i]} << (8 * i);
  return Accept(AddressClaimed{DecodeName(raw)});
}

Frame Encode(const Request& msg, std::uint8_t source, std::uint8_t destination,
             std::uint8_t priority) {
  EHSTEER_CHECK(msg.requested_pgn <= kPgnMask);
  Frame f = MakeExtended(priority, kRequestPgn, source, destination, kRequestDlc);
  for (int i = 0; i < 3; ++i) f.data[i] = static_cast<std::uint8_t>(msg.requested_pgn >> (8 * i));
  return f;
}

DecodeResult<Request> DecodeRequest(const Frame& frame) {
  if (const char* why = CheckExtended(frame, kRequestPgn, kRequestDlc)) {
    return Reject<Request>(why);
  }
  const std::uint32_t pgn = frame.data[0] | frame.data[1] << 8 | std::uint32_t{frame.data[2]} << 16;
  if (pgn > kPgnMask) return Reject<Request>("requested PGN wider than 18 bits");
  return Accept(Request{pgn});
}

}  // namespace ehsteer::can
