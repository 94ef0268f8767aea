#include "can/bit_timing.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "can/test/test_frames.h"

namespace ehsteer::can {
namespace {

using test::MakeFrame;

/// CRC-15 as the remainder of M(x) * x^15 divided by the generator, by plain long division:
/// an algorithm independent of the shift register in bit_timing.cc.
std::uint16_t CrcByLongDivision(const std::uint8_t* bits, int count) {
  constexpr std::uint32_t kGenerator = 0xC599;  // x^15+x^14+x^10+x^8+x^7+x^4+x^3+1
  std::vector<int> work(bits, bits + count);
  work.resize(static_cast<std::size_t>(count) + 15, 0);
  for (int i = 0; i < count; ++i) {
    if (work[static_cast<std::size_t>(i)] == 0) continue;
    for (int k = 0; k < 16; ++k) {
      work[static_cast<std::size_t>(i) + static_cast<std::size_t>(k)] ^=
          static_cast<int>((kGenerator >> (15 - k)) & 1u);
    }
  }
  std::uint16_t crc = 0;
  for (int k = 0; k < 15; ++k) crc = static_cast<std::uint16_t>(crc << 1 | work[count + k]);
  return crc;
}

TEST(FrameBits, AllZeroStandardFrameIs53Bits) {
  // SOF, 11 id bits, RTR, IDE, r0, 4 DLC bits: 19 zeros; the CRC of zeros is 0: 34 zeros.
  // A stuff bit after zeros 5, 10, 15, 20, 25, 30 (each stuff bit starts a new run): 6.
  // 34 + 6 + 10 (CRC delimiter, ACK slot, ACK delimiter, 7 EOF) + 3 intermission = 53.
  const Frame f = MakeFrame(0x000, false, {});
  const StuffRegion r = BuildStuffRegion(f);
  EXPECT_EQ(r.count, 34);
  EXPECT_EQ(StuffBitCount(r.bits.data(), r.count), 6);
  EXPECT_EQ(FrameBitLength(f), 53);
}

TEST(FrameBits, StuffBitCountsTowardsTheNextRun) {
  const std::uint8_t five_zeros[] = {0, 0, 0, 0, 0};
  EXPECT_EQ(StuffBitCount(five_zeros, 5), 1);
  const std::uint8_t four_zeros[] = {0, 0, 0, 0};
  EXPECT_EQ(StuffBitCount(four_zeros, 4), 0);
  // 00000 [1] 1111 -> the inserted 1 and four 1s make a run of five: a second stuff bit.
  const std::uint8_t zeros_then_ones[] = {0, 0, 0, 0, 0, 1, 1, 1, 1};
  EXPECT_EQ(StuffBitCount(zeros_then_ones, 9), 2);
  const std::uint8_t ten_ones[] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(StuffBitCount(ten_ones, 10), 2);
  const std::uint8_t alternating[] = {0, 1, 0, 1, 0, 1, 0, 1};
  EXPECT_EQ(StuffBitCount(alternating, 8), 0);
}

TEST(FrameBits, UnstuffedLayoutMatchesCan20Formats) {
  for (std::uint8_t n = 0; n <= 8; ++n) {
    Frame f;
    f.dlc = n;
    f.extended = false;
    EXPECT_EQ(BuildStuffRegion(f).count, 34 + 8 * n);
    f.extended = true;
    EXPECT_EQ(BuildStuffRegion(f).count, 54 + 8 * n);
  }
}

TEST(FrameBits, ExtendedIdentifierBitsAreInWireOrder) {
  const StuffRegion r = BuildStuffRegion(MakeFrame(0x10000000, true, {}));
  EXPECT_EQ(r.bits[0], 0);   // SOF
  EXPECT_EQ(r.bits[1], 1);   // ID28
  EXPECT_EQ(r.bits[12], 1);  // SRR
  EXPECT_EQ(r.bits[13], 1);  // IDE
  EXPECT_EQ(r.bits[14], 0);  // ID17
}

TEST(FrameBits, CrcMatchesLongDivision) {
  std::mt19937 rng(15);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 50; ++i) {
    Frame f;
    f.extended = (i % 2) == 1;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? 0x1FFFFFFFu : 0x7FFu);
    f.dlc = static_cast<std::uint8_t>(i % 9);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(rng));
    const StuffRegion r = BuildStuffRegion(f);
    const int crc_start = r.count - 15;
    std::uint16_t crc_in_frame = 0;
    for (int k = 0; k < 15; ++k)
      crc_in_frame = static_cast<std::uint16_t>(crc_in_frame << 1 | r.bits[crc_start + k]);
    EXPECT_EQ(crc_in_frame, CrcByLongDivision(r.bits.data(), crc_start));
    EXPECT_EQ(Crc15(r.bits.data(), crc_start), crc_in_frame);
    // Running the register over message and CRC leaves remainder 0, as a receiver checks.
    EXPECT_EQ(Crc15(r.bits.data(), r.count), 0);
  }
}

TEST(FrameBits, LengthStaysWithinUnstuffedAndWorstCaseBounds) {
  // Database: an 8-byte extended frame is 131 bits unstuffed and at most 160 stuffed.
  std::mt19937 rng(160);
  for (int i = 0; i < 200; ++i) {
    Frame f;
    f.extended = (i % 2) == 0;
    f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? 0x1FFFFFFFu : 0x7FFu);
    f.dlc = static_cast<std::uint8_t>(rng() % 9);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng() & 0x0F);  // long runs of zeros
    const int region = f.extended ? 54 + 8 * f.dlc : 34 + 8 * f.dlc;
    const int unstuffed = region + 13;
    const int bits = FrameBitLength(f);
    EXPECT_GE(bits, unstuffed);
    EXPECT_LE(bits, unstuffed + (region - 1) / 4);
  }
  Frame eight;
  eight.extended = true;
  eight.dlc = 8;
  EXPECT_GE(FrameBitLength(eight), 131);
  EXPECT_LE(FrameBitLength(eight), 160);
}

TEST(FrameBits, WordParallelLengthEqualsTheBitByBitReference) {
  // Random frames with long runs (data nibbles 0x0/0xF, all-ones identifiers) and plain random
  // ones: the hot-path FrameBitLength must agree with the bit-by-bit reference on every one.
  std::mt19937 rng(11898);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    Frame f;
    f.extended = (i % 3) != 0;
    const std::uint32_t id_mask = f.extended ? 0x1FFFFFFFu : 0x7FFu;
    f.id = (i % 7 == 0 ? 0xFFFFFFFFu : static_cast<std::uint32_t>(rng())) & id_mask;
    f.dlc = static_cast<std::uint8_t>(rng() % 9);
    for (auto& b : f.data) {
      const unsigned r = rng();
      b = static_cast<std::uint8_t>(i % 2 == 0 ? ((r & 1u) ? 0xF0 : 0x00) | ((r & 2u) ? 0x0F : 0x00) : r);
    }
    ASSERT_EQ(FrameBitLength(f), ReferenceFrameBitLength(f)) << "frame " << i << " id " << f.id;
    ++checked;
  }
  EXPECT_EQ(checked, 20000);
}

TEST(Arbitration, LowerIdentifierWinsAndStandardBeatsExtendedOnEqualBase) {
  const Frame std_123 = MakeFrame(0x123, false, {});
  const Frame ext_123 = MakeFrame(0x123u << 18, true, {});
  const Frame ext_122_max = MakeFrame(0x122u << 18 | 0x3FFFF, true, {});
  EXPECT_LT(ArbitrationKey(MakeFrame(0x100, false, {})), ArbitrationKey(std_123));
  EXPECT_LT(ArbitrationKey(std_123), ArbitrationKey(ext_123));
  EXPECT_LT(ArbitrationKey(ext_122_max), ArbitrationKey(std_123));
  EXPECT_LT(ArbitrationKey(MakeFrame(0x0CAD1938, true, {})),
            ArbitrationKey(MakeFrame(0x0CAD1939, true, {})));
}

}  // namespace
}  // namespace ehsteer::can

namespace ehsteer::can {
namespace {

TEST(FrameBits, TableLengthEqualsTheReferenceForEveryDlcCodeAndExtremeFrames) {
  // DLC codes 9..15 (8 data bytes on the wire, the code in the DLC field), all-zero and
  // all-one identifiers and data: the longest runs and the most stuff bits.
  int checked = 0;
  for (const bool extended : {false, true}) {
    for (const std::uint32_t id : {0u, 0x7FFu, 0x1FFFFFFFu, 0x15555555u, 0x0AAAAAAAu}) {
      for (int dlc = 0; dlc <= 15; ++dlc) {
        for (const std::uint8_t fill : {0x00, 0xFF, 0x55, 0x0F, 0xF0, 0x83}) {
          Frame f;
          f.extended = extended;
          f.id = id & (extended ? 0x1FFFFFFFu : 0x7FFu);
          f.dlc = static_cast<std::uint8_t>(dlc);
          f.data.fill(fill);
          ASSERT_EQ(FrameBitLength(f), ReferenceFrameBitLength(f))
              << "ext " << extended << " id " << f.id << " dlc " << dlc << " fill " << int{fill};
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 2 * 5 * 16 * 6);
}

}  // namespace
}  // namespace ehsteer::can
