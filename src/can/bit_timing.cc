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
// virtual bus): the stuffing region packed into bytes, MSB first; CRC-15 and the stuff-bit count
// a byte at a time from tables, the last 0-7 bits one at a time. The bit-per-byte functions
// above stay the reference it is tested against (test/bit_timing_test.cc).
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

// The stuffing region as it is built: whole bytes, then the 0-7 bits not yet a byte
// (right-aligned in `tail`).
struct PackedBytes {
  std::array<std::uint8_t, (kMaxStuffRegionBits + 7) / 8> bytes{};
  int full = 0;
  std::uint64_t tail = 0;
  int tail_bits = 0;
  // `width` <= 56: the tail holds fewer than 8 bits before, so at most 63 after.
  void Append(std::uint64_t value, int width) {
    tail = tail << width | (value & ((std::uint64_t{1} << width) - 1));
    tail_bits += width;
    while (tail_bits >= 8) {
      tail_bits -= 8;
      bytes[static_cast<std::size_t>(full++)] = static_cast<std::uint8_t>(tail >> tail_bits);
    }
  }
  int count() const { return 8 * full + tail_bits; }
  unsigned TailBit(int i) const { return static_cast<unsigned>(tail >> (tail_bits - 1 - i)) & 1u; }
};

std::uint16_t PackedCrc15(const PackedBytes& b) {
  std::uint16_t crc = 0;
  for (int k = 0; k < b.full; ++k) {
    const unsigned byte = b.bytes[static_cast<std::size_t>(k)];
    crc = static_cast<std::uint16_t>(((crc << 8) & 0x7FFF) ^ kCrc15Table[((crc >> 7) ^ byte) & 0xFFu]);
  }
  for (int i = 0; i < b.tail_bits; ++i) {
    const bool feedback = (b.TailBit(i) != 0) != ((crc >> 14) & 1u);
    crc = static_cast<std::uint16_t>((crc << 1) & 0x7FFF);
    if (feedback) crc ^= kCrc15Polynomial;
  }
  return crc;
}

// Stuffing as a state machine over the bits: the state is the last bit sent (0, 1, or none yet)
// and the length of its run (1..4); a fifth equal bit inserts a complementary stuff bit, which
// starts a new run of 1. A table gives, per state and data byte, the state after the byte and
// the stuff bits it inserted.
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
constexpr std::array<std::array<StuffEntry, 256>, kStuffStates> MakeStuffTable() {
  std::array<std::array<StuffEntry, 256>, kStuffStates> table{};
  for (int state = 0; state < kStuffStates; ++state) {
    for (unsigned byte = 0; byte < 256; ++byte) {
      StuffState s = StateOf(state);
      int stuffed = 0;
      for (int i = 7; i >= 0; --i) stuffed += StuffStep(s, (byte >> i) & 1u);
      table[static_cast<std::size_t>(state)][byte] = {static_cast<std::uint8_t>(StateIndex(s)),
                                                      static_cast<std::uint8_t>(stuffed)};
    }
  }
  return table;
}
constexpr auto kStuffTable = MakeStuffTable();

int PackedStuffBitCount(const PackedBytes& b) {
  int stuffed = 0;
  int state = 0;
  for (int k = 0; k < b.full; ++k) {
    const StuffEntry e = kStuffTable[static_cast<std::size_t>(state)][b.bytes[static_cast<std::size_t>(k)]];
    stuffed += e.stuffed;
    state = e.next_state;
  }
  StuffState s = StateOf(state);
  for (int i = 0; i < b.tail_bits; ++i) stuffed += StuffStep(s, b.TailBit(i));
  return stuffed;
}

}  // namespace

int FrameBitLength(const Frame& frame) {
  PackedBytes b;
  // SOF..DLC as one field: SOF 0 | ID | (SRR, IDE) 11 | ID low | RTR, r1, r0 000 | DLC.
  const std::uint64_t dlc = frame.dlc & 0xFu;
  if (frame.extended) {
    const std::uint64_t base = (frame.id >> 18) & 0x7FFu;
    const std::uint64_t low = frame.id & 0x3FFFFu;
    b.Append((((base << 2 | 0b11u) << 18 | low) << 3) << 4 | dlc, 1 + 11 + 2 + 18 + 3 + 4);
  } else {
    b.Append((static_cast<std::uint64_t>(frame.id & 0x7FFu) << 3) << 4 | dlc, 1 + 11 + 3 + 4);
  }
  const int bytes = std::min<int>(frame.dlc, 8);
  for (int i = 0; i < bytes; ++i) b.Append(frame.data[static_cast<std::size_t>(i)], 8);
  b.Append(PackedCrc15(b), 15);
  return b.count() + PackedStuffBitCount(b) + kCrcDelimiterAckEofBits + kIntermissionBits;
}

int ReferenceFrameBitLength(const Frame& frame) {
  const StuffRegion r = BuildStuffRegion(frame);
  return r.count + StuffBitCount(r.bits.data(), r.count) + kCrcDelimiterAckEofBits +
         kIntermissionBits;
}

}  // namespace ehsteer::can
