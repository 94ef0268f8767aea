// Exact on-wire length of a classic CAN 2.0 data frame (ISO 11898-1), for the bus timing model.
//
// Bit sequence, dominant = 0:
//   standard: SOF | ID[10:0] | RTR | IDE | r0 | DLC[3:0] | DATA | CRC[14:0]
//   extended: SOF | ID[28:18] | SRR=1 | IDE=1 | ID[17:0] | RTR | r1 | r0 | DLC | DATA | CRC
// followed by the fixed-form tail CRC delimiter (1) | ACK slot (1) | ACK delimiter (1) |
// EOF (7) and the 3-bit intermission before the next SOF. Data frames only (RTR = 0), reserved
// bits dominant as transmitted. CRC-15 polynomial x^15+x^14+x^10+x^8+x^7+x^4+x^3+1 (0x4599),
// register initialised to 0, over SOF..DATA. Bit stuffing covers SOF..CRC: after five equal
// bits a complementary bit is inserted, and it counts towards the next run.
// Unstuffed length including intermission: 47 + 8n bits (standard), 67 + 8n (extended).
#pragma once

#include <array>
#include <cstdint>

#include "can/frame.h"

namespace ehsteer::can {

inline constexpr int kCrcDelimiterAckEofBits = 1 + 2 + 7;
inline constexpr int kIntermissionBits = 3;
/// SOF..CRC of an extended frame with 8 data bytes, the longest stuffing region.
inline constexpr int kMaxStuffRegionBits = 1 + 11 + 2 + 18 + 3 + 4 + 64 + 15;

/// The stuffing region SOF..CRC before stuffing, one bit (0 or 1) per element.
struct StuffRegion {
  std::array<std::uint8_t, kMaxStuffRegionBits> bits{};
  int count = 0;
};

/// CRC-15 over `count` bits, each 0 or 1.
std::uint16_t Crc15(const std::uint8_t* bits, int count);
/// SOF..CRC of `frame` (DLC field = dlc & 0xF, min(dlc, 8) data bytes), CRC computed.
StuffRegion BuildStuffRegion(const Frame& frame);
/// Number of stuff bits the transmitter inserts in `bits`.
int StuffBitCount(const std::uint8_t* bits, int count);
/// Bits the frame occupies the bus: stuffed SOF..CRC + delimiter/ACK/EOF + intermission.
/// Byte-wise (table CRC-15, table stuffing state machine): the bus model's hot path.
int FrameBitLength(const Frame& frame);
/// The same length computed bit by bit from BuildStuffRegion, Crc15 and StuffBitCount: the
/// reference FrameBitLength is tested against.
int ReferenceFrameBitLength(const Frame& frame);

/// Key whose numeric order is the CAN arbitration order (lower wins). The base identifier
/// (11-bit ID, or the top 11 bits of a 29-bit ID) decides first; on equal base a standard
/// frame wins because its RTR/IDE bits are dominant where an extended frame sends SRR/IDE
/// recessive; two extended frames then compare their low 18 bits.
constexpr std::uint32_t ArbitrationKey(const Frame& frame) {
  if (!frame.extended) return (frame.id & 0x7FFu) << 20;
  const std::uint32_t base = (frame.id >> 18) & 0x7FFu;
  return base << 20 | 1u << 19 | 1u << 18 | (frame.id & 0x3FFFFu);
}

}  // namespace ehsteer::can
