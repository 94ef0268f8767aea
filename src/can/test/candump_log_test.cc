#include "can/candump_log.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "can/messages.h"
#include "can/test/test_frames.h"
#include "can/virtual_bus.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

using test::MakeFrame;
using test::TempPath;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

constexpr TimeNs kEpoch2023 = 1'700'000'000 * kNsPerS;

TEST(CandumpFormat, WritesDatabaseExampleLine) {
  const Frame f = MakeFrame(0x0CFE3080, true, {0x7D, 0xFF, 0x31, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF});
  EXPECT_EQ(FormatCandumpLine(kEpoch2023, "can0", f),
            "(1700000000.000000) can0 0CFE3080#7DFF31FFFFFFFFFF");
}

TEST(CandumpFormat, StandardIdHasThreeDigitsAndTimeIsTruncatedToMicroseconds) {
  EXPECT_EQ(FormatCandumpLine(1'000'001'999, "can1", MakeFrame(0x105, false, {0x00, 0x80})),
            "(0000000001.000001) can1 105#0080");
  EXPECT_EQ(FormatCandumpLine(0, "vcan0", MakeFrame(0x00A, false, {})),
            "(0000000000.000000) vcan0 00A#");
}

TEST(CandumpParse, ReadsExampleLine) {
  const auto r = ParseCandumpLine("(1700000000.000000) can0 0CFE3080#7DFF31FFFFFFFFFF");
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.record.timestamp, kEpoch2023);
  EXPECT_EQ(r.record.interface, "can0");
  EXPECT_EQ(r.record.frame,
            MakeFrame(0x0CFE3080, true, {0x7D, 0xFF, 0x31, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  // And the payload is the valve command of the database.
  EXPECT_EQ(SetPointOf(DecodeAuxValveCommand(r.record.frame).value), 125);
}

TEST(CandumpParse, AcceptsLowercaseHexAndOtherFractionLengths) {
  const auto r = ParseCandumpLine("(12.5) can0 105#0a80  ");
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.record.timestamp, 12'500'000'000);
  EXPECT_EQ(r.record.frame, MakeFrame(0x105, false, {0x0A, 0x80}));
}

TEST(CandumpParse, RejectsMalformedLinesWithReason) {
  const char* bad[] = {
      "1700000000.000000) can0 123#00",                   // no '('
      "(1700000000) can0 123#00",                         // no fraction
      "(1700000000.000000)can0 123#00",                   // no space
      "(1700000000.000000) can0",                         // no frame
      "(1700000000.000000) can0 1234#00",                 // 4-digit id
      "(1700000000.000000) can0 800#00",                  // 11-bit id above 0x7FF
      "(1700000000.000000) can0 2CFE3080#00",             // flag bits above 29
      "(1700000000.000000) can0 123#0",                   // odd hex digits
      "(1700000000.000000) can0 123#001122334455667788",  // 9 bytes
      "(1700000000.000000) can0 123#R",                   // remote frame
      "(1700000000.000000) can0 123##1001122",            // CAN FD
      "(1700000000.000000) can0 123#0011_9",              // DLC code
      "(1700000000.000000) can0 123#00 junk",             // trailing garbage
      "(1700000000.000000) can0 123 00",                  // no '#'
  };
  for (const char* line : bad) {
    const auto r = ParseCandumpLine(line);
    EXPECT_FALSE(r.ok) << line;
    EXPECT_STRNE(r.reason, "") << line;
  }
}

TEST(CandumpLog, WriteThenReadRoundTrips) {
  const std::string path = TempPath("roundtrip.log");
  std::vector<CandumpRecord> written = {
      {kEpoch2023 + 1'000, "can1", Encode(TargetAngle{true, -3.21})},
      {kEpoch2023 + 212'000, "can2", Encode(AuxValveCommandFromSetPoint(-80), 0x19)},
      {kEpoch2023 + 5 * kNsPerMs, "can1",
       Encode(GuidanceSystemCommand{12.0, CurvatureCommandStatus::kIntendedForSteering}, 0x1C,
              0x19)},
      {kEpoch2023 + 6 * kNsPerMs, "can1", MakeFrame(0x7FF, false, {})},
  };
  {
    CandumpWriter writer(path);
    for (const auto& r : written) writer.Write(r.timestamp, r.interface, r.frame);
    EXPECT_TRUE(writer.Ok());
  }
  EXPECT_EQ(ReadCandumpLog(path), written);
  std::remove(path.c_str());
}

TEST(CandumpLog, ReaderNamesLineOfMalformedRecord) {
  const std::string path = TempPath("malformed.log");
  {
    std::ofstream out(path);
    out << "(1.000000) can0 105#0080\n"
        << "\n"
        << "(1.000100) can0 105#00GG\n";
  }
  CandumpReader reader(path);
  auto r = reader.Next();
  EXPECT_EQ(r.status, CandumpReader::Status::kRecord);
  EXPECT_EQ(r.line_number, 1);
  r = reader.Next();
  EXPECT_EQ(r.status, CandumpReader::Status::kError);
  EXPECT_EQ(r.line_number, 3);
  EXPECT_STREQ(r.reason, "unexpected characters after the data");
  try {
    ReadCandumpLog(path);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":3: unexpected characters after the data");
  }
  std::remove(path.c_str());
}

TEST(CandumpLog, MissingFileIsAConfigError) {
  EXPECT_THROW(CandumpReader(::testing::TempDir() + "/does/not/exist.log"), ConfigError);
}

TEST(CandumpLog, WriterRecordsBusTrafficAsSink) {
  const std::string path = TempPath("sink.log");
  {
    CandumpWriter writer(path);
    VirtualBusParams p;
    p.channel = 2;
    VirtualBus bus(p);
    bus.AddSink(&writer);
    const int a = bus.Attach();
    bus.Attach();
    ASSERT_TRUE(bus.Send(a, MakeFrame(0x000, false, {}), 0));
    bus.AdvanceTo(kNsPerMs);
  }
  EXPECT_EQ(ReadAll(path), "(0000000000.000212) can2 000#\n");
  std::remove(path.c_str());
}

// Two channels advanced one after the other (as the simulation does) hand the sink channel 1's
// frames up to t before channel 2's: the merged log stepped back. It must be in time order.
TEST(CandumpLog, MergedChannelsAreWrittenInTimeOrderOnTheGivenEpoch) {
  const std::string path = TempPath("merged.log");
  {
    CandumpWriter writer(path, "can", "", kEpoch2023);
    VirtualBusParams p1;
    p1.channel = 1;
    VirtualBusParams p2;
    p2.channel = 2;
    VirtualBus bus1(p1);
    VirtualBus bus2(p2);
    bus1.AddSink(&writer);
    bus2.AddSink(&writer);
    const int a1 = bus1.Attach();
    bus1.Attach();
    const int a2 = bus2.Attach();
    bus2.Attach();
    for (int ms = 0; ms < 200; ++ms) {
      const TimeNs t = ms * kNsPerMs;
      ASSERT_TRUE(bus1.Send(a1, MakeFrame(0x105, false, {1, 2}), t));
      if (ms % 3 == 0) {
        ASSERT_TRUE(bus2.Send(a2, MakeFrame(0x0CFE3019, true, {1, 2, 3, 4, 5, 6, 7, 8}), t));
      }
      bus1.AdvanceTo(t + 5 * kNsPerMs);  // channel 1 first, five milliseconds ahead
      bus2.AdvanceTo(t + 5 * kNsPerMs);
    }
    writer.Flush();
    EXPECT_EQ(writer.ReorderMoved(), 0u);
  }
  CandumpReader reader(path);
  TimeNs last = 0;
  int records = 0;
  int channel2 = 0;
  for (auto r = reader.Next(); r.status == CandumpReader::Status::kRecord; r = reader.Next()) {
    EXPECT_GE(r.record.timestamp, last) << "line " << r.line_number << " steps back";
    EXPECT_GE(r.record.timestamp, kEpoch2023) << "timestamps on the run's epoch";
    EXPECT_LT(r.record.timestamp, kEpoch2023 + kNsPerS);
    last = r.record.timestamp;
    ++records;
    if (r.record.interface == "can2") ++channel2;
  }
  EXPECT_EQ(records, 200 + 67);
  EXPECT_EQ(channel2, 67);
  std::remove(path.c_str());
}

TEST(TimeOrderBuffer, AFrameLaterThanTheWindowKeepsTheOrderAndIsCounted) {
  TimeOrderBuffer buffer(10 * kNsPerMs);
  std::vector<TimeNs> out;
  const auto emit = [&out](const TimeOrderBuffer::Entry& e) { out.push_back(e.timestamp); };
  buffer.Push(Frame{}, 30 * kNsPerMs, 1, emit);
  buffer.Push(Frame{}, 25 * kNsPerMs, 2, emit);  // within the window: put in order
  buffer.Push(Frame{}, 50 * kNsPerMs, 1, emit);  // releases 25 and 30
  buffer.Push(Frame{}, 20 * kNsPerMs, 2, emit);  // too late: released at 30, counted
  buffer.Drain(emit);
  EXPECT_EQ(out, (std::vector<TimeNs>{25 * kNsPerMs, 30 * kNsPerMs, 30 * kNsPerMs, 50 * kNsPerMs}));
  EXPECT_EQ(buffer.moved(), 1u);
}

}  // namespace
}  // namespace ehsteer::can
