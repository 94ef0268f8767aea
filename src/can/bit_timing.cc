#include "can/bit_timing.h"

#include <algorithm>

namespace ehsteer::can {
namespace {

constexpr std::uint16_t kCrc15Polynomial = 0x4599;

void Append(StuffRegion& r, std::uint32_t value, int width) {
  for (int i = width - 1; i >= 0; --i) {
    r.bits[static_cast<std::size_t>(r.count++)] = static_cast<std::uint8_t>((value >> i) & 1u);
  }
}

}  // namespace

std::uint16_t Crc15(const std::uint8_t* bits, int count) {
  std::uint16_t crc = 0;
  for (int i = 0; i < count; ++i) {
    const bool feedback = (bits[i] != 0) != ((crc >> 14) & 1u);
    crc = static_cast<std::uint16_t>((crc << 1) & 0x7FFF);
    if (feedback) crc ^= kCrc15Polynomial;
  }
  return crc;
}

StuffRegion BuildStuffRegion(const Frame& frame) {
  StuffRegion r;
  Append(r, 0, 1);  // SOF
  if (frame.extended) {
    Append(r, (frame.id >> 18) & 0x7FF, 11);
    Append(r, 1, 1);  // SRR
    Append(r, 1, 1);  // IDE
    Append(r, frame.id & 0x3FFFF, 18);
    Append(r, 0, 1);  // RTR: data frame
    Append(r, 0, 2);  // r1, r0
  } else {
    Append(r, frame.id & 0x7FF, 11);
    Append(r, 0, 1);  // RTR
    Append(r, 0, 1);  // IDE
    Append(r, 0, 1);  // r0
  }
  Append(r, frame.dlc & 0xF, 4);
  const int bytes = std::min<int>(frame.dlc, 8);
  for (int i = 0; i < bytes; ++i) Append(r, frame.data[static_cast<std::size_t>(i)], 8);
  const std::uint16_t crc = Crc15(r.bits.data(), r.count);
  Append(r, crc, 15);
  return r;
}

int StuffBitCount(const std::uint8_t* bits, int count) {
  int stuffed = 0;
  int run = 0;
  std::uint8_t last = 2;  // matches no bit, so the first bit starts a run of 1
  for (int i = 0; i < count; ++i) {
    if (bits[i] == last) {
      ++run;
    } else {
      last = bits[i];
      run = 1;
    }
    if (run == 5) {
      // The inserted complement starts a new run of length 1.
      ++stuffed;
      last = static_cast<std::uint8_t>(1 - last);
      run = 1;
    }
  }
  return stuffed;
}

namespace {

// Byte-wise form of the same computation for the bus model's hot path (every frame on a
// virtual bus): CRC-15 and the stuff-bit count a byte at a time from tables, straight from the
// frame's fields. The bit-per-byte functions above stay the reference it is tested against
// (test/bit_timing_test.cc).
//
// CRC: a register initialised to 0 stays 0 over leading 0 bits, so SOF..DLC (39 bits extended,
// 19 standard, SOF = 0) is fed as the same number in 40 or 24 bits, i.e. whole bytes, and the
// data bytes follow aligned. Stuffing starts at SOF: the first 7 (extended) or 3 (standard) bits
// go through a 7- or 3-bit table, then the rest of the header, the data and the CRC's top 8 bits
// as bytes, the CRC's low 7 bits through the 7-bit table again.
constexpr std::array<std::uint16_t, 256> MakeCrc15Table() {
  std::array<std::uint16_t, 256> table{};
  for (unsigned top = 0; top < 256; ++top) {
    std::uint16_t crc = static_cast<std::uint16_t>(top << 7);
    for (int i = 0; i < 8; ++i) {
      const bool feedback = (crc >> 14) & 1u;
      crc = static_cast<std::uint16_t>((crc << 1) & 0x7FFF);
      if (feedback) crc ^= kCrc15Polynomial;
    }
    table[top] = crc;
  }
  return table;
}
constexpr std::array<std::uint16_t, 256> kCrc15Table = MakeCrc15Table();

inline unsigned CrcByte(unsigned crc, unsigned byte) {
  return ((crc << 8) & 0x7FFFu) ^ kCrc15Table[((crc >> 7) ^ byte) & 0xFFu];
}

// Stuffing as a state machine over the bits: the state is the last bit sent (0, 1, or none yet)
// and the length of its run (1..4); a fifth equal bit inserts a complementary stuff bit, which
// starts a new run of 1. A table gives, per state and chunk of W bits (MSB first), the state
// after the chunk and the stuff bits it inserted.
struct StuffState {
  std::uint8_t last = 2;  // 2: no bit yet
  std::uint8_t run = 0;
};
constexpr int StateIndex(StuffState s) { return s.last == 2 ? 0 : 1 + s.last * 4 + (s.run - 1); }
constexpr StuffState StateOf(int index) {
  if (index == 0) return {};
  return {static_cast<std::uint8_t>((index - 1) / 4), static_cast<std::uint8_t>((index - 1) % 4 + 1)};
}
constexpr int StuffStep(StuffState& s, unsigned bit) {
  if (bit == s.last) {
    ++s.run;
  } else {
    s.last = static_cast<std::uint8_t>(bit);
    s.run = 1;
  }
  if (s.run < 5) return 0;
  s.last = static_cast<std::uint8_t>(1 - s.last);
  s.run = 1;
  return 1;
}
constexpr int kStuffStates = 9;
struct StuffEntry {
  std::uint8_t next_state;
  std::uint8_t stuffed;
};
template <int W>
constexpr std::array<std::array<StuffEntry, (1u << W)>, kStuffStates> MakeStuffTable() {
  std::array<std::array<StuffEntry, (1u << W)>, kStuffStates> table{};
  for (int state = 0; state < kStuffStates; ++state) {
    for (unsigned chunk = 0; chunk < (1u << W); ++chunk) {
      StuffState s = StateOf(state);
      int stuffed = 0;
      for (int i = W - 1; i >= 0; --i) stuffed += StuffStep(s, (chunk >> i) & 1u);
      table[static_cast<std::size_t>(state)][chunk] = {static_cast<std::uint8_t>(StateIndex(s)),
                                                       static_cast<std::uint8_t>(stuffed)};
    }
  }
  return table;
}
constexpr auto kStuff8 = MakeStuffTable<8>();
constexpr auto kStuff7 = MakeStuffTable<7>();
constexpr auto kStuff3 = MakeStuffTable<3>();

// Runs one chunk through a stuff table.
template <typename Table>
inline void StuffChunk(const Table& table, unsigned chunk, unsigned& state, unsigned& stuffed) {
  const StuffEntry e = table[state][chunk];
  stuffed += e.stuffed;
  state = e.next_state;
}

}  // namespace

int FrameBitLength(const Frame& frame) {
  const unsigned dlc = frame.dlc & 0xFu;
  const unsigned bytes = std::min<unsigned>(frame.dlc, 8);
  unsigned crc = 0;
  unsigned state = 0;
  unsigned stuffed = 0;
  int header_bits = 0;
  if (frame.extended) {
    // After SOF: ID[28:18] | SRR IDE = 11 | ID[17:0] | RTR r1 r0 = 000 | DLC: 38 bits.
    const std::uint64_t h = ((((std::uint64_t{(frame.id >> 18) & 0x7FFu} << 2 | 0b11u) << 18 |
                               (frame.id & 0x3FFFFu)) << 3) << 4) | dlc;
    for (int shift = 32; shift >= 0; shift -= 8) crc = CrcByte(crc, static_cast<unsigned>(h >> shift) & 0xFFu);
    StuffChunk(kStuff7, static_cast<unsigned>(h >> 32), state, stuffed);  // SOF + ID[28:23]
    for (int shift = 24; shift >= 0; shift -= 8) {
      StuffChunk(kStuff8, static_cast<unsigned>(h >> shift) & 0xFFu, state, stuffed);
    }
    header_bits = 39;
  } else {
    // After SOF: ID[10:0] | RTR IDE r0 = 000 | DLC: 18 bits.
    const unsigned h = (frame.id & 0x7FFu) << 7 | dlc;
    crc = CrcByte(CrcByte(CrcByte(0, h >> 16), (h >> 8) & 0xFFu), h & 0xFFu);
    StuffChunk(kStuff3, h >> 16, state, stuffed);  // SOF + ID[10:9]
    StuffChunk(kStuff8, (h >> 8) & 0xFFu, state, stuffed);
    StuffChunk(kStuff8, h & 0xFFu, state, stuffed);
    header_bits = 19;
  }
  for (unsigned i = 0; i < bytes; ++i) {
    const unsigned byte = frame.data[i];
    crc = CrcByte(crc, byte);
    StuffChunk(kStuff8, byte, state, stuffed);
  }
  StuffChunk(kStuff8, crc >> 7, state, stuffed);
  StuffChunk(kStuff7, crc & 0x7Fu, state, stuffed);
  return header_bits + 8 * static_cast<int>(bytes) + 15 + static_cast<int>(stuffed) +
         kCrcDelimiterAckEofBits + kIntermissionBits;
}

int ReferenceFrameBitLength(const Frame& frame) {
  const StuffRegion r = BuildStuffRegion(frame);
  return r.count + StuffBitCount(r.bits.data(), r.count) + kCrcDelimiterAckEofBits +
         kIntermissionBits;
}

}  // namespace ehsteer::can
