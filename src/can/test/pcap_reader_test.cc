#include "can/pcap_reader.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "can/pcap_writer.h"
#include "can/test/test_frames.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

using test::MakeFrame;

std::vector<std::uint8_t> Capture(std::initializer_list<std::pair<TimeNs, Frame>> frames) {
  const auto header = PcapGlobalHeader();
  std::vector<std::uint8_t> bytes(header.begin(), header.end());
  for (const auto& [t, f] : frames) {
    const auto record = PcapRecord(t, f);
    bytes.insert(bytes.end(), record.begin(), record.end());
  }
  return bytes;
}

/// Every 32-bit header field of a little-endian capture rewritten big-endian (the magic too).
std::vector<std::uint8_t> Swapped(std::vector<std::uint8_t> bytes) {
  const auto swap_at = [&bytes](std::size_t i) {
    std::swap(bytes[i], bytes[i + 3]);
    std::swap(bytes[i + 1], bytes[i + 2]);
  };
  swap_at(0);
  std::swap(bytes[4], bytes[5]);  // version major, minor: 16 bits each
  std::swap(bytes[6], bytes[7]);
  for (std::size_t i = 8; i < kPcapGlobalHeaderBytes; i += 4) swap_at(i);
  for (std::size_t r = kPcapGlobalHeaderBytes; r < bytes.size(); r += kPcapRecordBytes) {
    for (std::size_t i = 0; i < 16; i += 4) swap_at(r + i);  // the SocketCAN id stays big-endian
  }
  return bytes;
}

std::string ErrorOf(const std::vector<std::uint8_t>& bytes) {
  try {
    ParsePcap(bytes, "x.pcap");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const Frame kExtended = MakeFrame(0x0CFE3019, true, {0x7D, 0xFC, 0x31, 0xFF, 0xFF});
const Frame kStandard = MakeFrame(0x105, false, {0x00, 0x80});

TEST(PcapReader, ReadsBackWhatThePcapWriterWrote) {
  const auto records = ParsePcap(Capture({{1'500'250'000, kExtended}, {2 * kNsPerS, kStandard}}), "x");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].timestamp, 1'500'250'000);
  EXPECT_EQ(records[0].interface, "pcap");
  EXPECT_EQ(records[0].frame, kExtended);
  EXPECT_EQ(records[1].timestamp, 2 * kNsPerS);
  EXPECT_EQ(records[1].frame, kStandard);
}

TEST(PcapReader, ReadsABigEndianCaptureAsTheSameFrames) {
  const auto little = Capture({{1'500'250'000, kExtended}, {3, kStandard}});
  EXPECT_EQ(ParsePcap(Swapped(little), "x"), ParsePcap(little, "x"));
}

TEST(PcapReader, ReadsNanosecondTimestampsWithTheNanosecondMagic) {
  auto bytes = Capture({{0, kStandard}});
  bytes[0] = 0x4D;  // 0xA1B23C4D little-endian
  bytes[1] = 0x3C;
  bytes[kPcapGlobalHeaderBytes + 4] = 0x07;  // ts fraction 7 ns
  EXPECT_EQ(ParsePcap(bytes, "x").at(0).timestamp, 7);
}

TEST(PcapReader, AnEmptyCaptureHasNoRecords) {
  EXPECT_TRUE(ParsePcap(Capture({}), "x").empty());
}

TEST(PcapReader, RejectsATruncatedGlobalHeader) {
  auto bytes = Capture({});
  bytes.pop_back();
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: truncated pcap header");
}

TEST(PcapReader, RejectsAnUnknownMagic) {
  auto bytes = Capture({});
  bytes[0] = 0x00;
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: not a pcap file (unknown magic number)");
}

TEST(PcapReader, RejectsAnotherLinkTypeNamingIt) {
  auto bytes = Capture({});
  bytes[20] = 1;  // Ethernet
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: link type 1 is not LINKTYPE_CAN_SOCKETCAN (227)");
}

TEST(PcapReader, RejectsATruncatedRecordNamingItsNumber) {
  auto bytes = Capture({{0, kStandard}, {1, kStandard}});
  bytes.resize(bytes.size() - 1);
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: record 2: truncated frame");
  bytes.resize(kPcapGlobalHeaderBytes + kPcapRecordBytes + 15);
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: record 2: truncated record header");
}

TEST(PcapReader, RejectsErrorRemoteAndCanFdFrames) {
  const std::size_t id = kPcapGlobalHeaderBytes + 16;
  auto error = Capture({{0, kStandard}});
  error[id] = 0x20;
  EXPECT_EQ(ErrorOf(error), "x.pcap: record 1: error frames are not supported");
  auto remote = Capture({{0, kStandard}});
  remote[id] = 0x40;
  EXPECT_EQ(ErrorOf(remote), "x.pcap: record 1: remote frames are not supported");
  auto fd = Capture({{0, kStandard}});
  fd[id + 4] = 12;
  EXPECT_EQ(ErrorOf(fd), "x.pcap: record 1: length 12 (CAN FD is not supported)");
}

TEST(PcapReader, RejectsARecordShorterThanItsHeaderOrItsLength) {
  auto bytes = Capture({{0, kStandard}});
  bytes[kPcapGlobalHeaderBytes + 8] = 7;  // incl_len 7
  bytes.resize(kPcapGlobalHeaderBytes + 16 + 7);
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: record 1: frame shorter than a SocketCAN header");
  bytes = Capture({{0, kStandard}});
  bytes[kPcapGlobalHeaderBytes + 8] = 9;  // incl_len 9: the header and 1 of the 2 data bytes
  bytes.resize(kPcapGlobalHeaderBytes + 16 + 9);
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: record 1: frame shorter than its length");
}

TEST(PcapReader, RejectsAnElevenBitIdentifierAbove7FF) {
  auto bytes = Capture({{0, kStandard}});
  bytes[kPcapGlobalHeaderBytes + 18] = 0x08;  // id 0x0805 without the extended flag
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: record 1: 11-bit identifier above 0x7FF");
}

TEST(PcapReader, RejectsAFractionOfAWholeSecond) {
  auto bytes = Capture({{0, kStandard}});
  const std::uint32_t million = 1'000'000;
  for (int i = 0; i < 4; ++i) {
    bytes[kPcapGlobalHeaderBytes + 4 + i] = static_cast<std::uint8_t>(million >> (8 * i));
  }
  EXPECT_EQ(ErrorOf(bytes), "x.pcap: record 1: timestamp fraction out of range");
}

TEST(PcapReader, ReadsAFileAndNamesAMissingOne) {
  const std::string path = test::TempPath("reader.pcap");
  {
    PcapWriter writer(path);
    writer.Write(5, kExtended);
  }
  EXPECT_EQ(ReadPcapFile(path).at(0).frame, kExtended);
  std::remove(path.c_str());
  EXPECT_THROW(ReadPcapFile(path), ConfigError);
}

}  // namespace
}  // namespace ehsteer::can
