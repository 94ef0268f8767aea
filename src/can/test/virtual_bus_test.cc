#include "can/virtual_bus.h"

#include <gtest/gtest.h>

#include "common/test/counting_allocator.h"

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "can/bit_timing.h"
#include "can/messages.h"
#include "can/test/test_frames.h"
#include "common/error.h"


namespace ehsteer::can {
namespace {

using test::MakeFrame;

constexpr TimeNs kBit250k = 4'000;

VirtualBusParams Params250k() {
  VirtualBusParams p;
  p.bit_rate_bps = 250'000;
  p.channel = 2;
  return p;
}

TimeNs Duration(const Frame& f, TimeNs bit_ns) { return FrameBitLength(f) * bit_ns; }

TEST(VirtualBus, DeliversExactlyAfterStuffedBitTime) {
  VirtualBus bus(Params250k());
  const int tx = bus.Attach();
  const int rx = bus.Attach();
  const Frame zero = MakeFrame(0x000, false, {});  // 53 bits (see bit_timing_test)
  constexpr TimeNs kSent = 1'000;
  ASSERT_TRUE(bus.Send(tx, zero, kSent));
  Frame got;
  TimeNs t = 0;
  bus.AdvanceTo(kSent + 53 * kBit250k - 1);
  EXPECT_FALSE(bus.Receive(rx, got, t));
  bus.AdvanceTo(kSent + 53 * kBit250k);
  ASSERT_TRUE(bus.Receive(rx, got, t));
  EXPECT_EQ(t, kSent + 212'000);
  EXPECT_EQ(got, zero);
}

TEST(VirtualBus, SenderDoesNotReceiveItsOwnFrameButEveryOtherPortDoes) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  const int b = bus.Attach();
  const int c = bus.Attach();
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x105, false, {0x00, 0x80}), 0));
  bus.AdvanceTo(kNsPerMs);
  Frame f;
  TimeNs t = 0;
  EXPECT_FALSE(bus.Receive(a, f, t));
  EXPECT_TRUE(bus.Receive(b, f, t));
  EXPECT_TRUE(bus.Receive(c, f, t));
  EXPECT_EQ(bus.StatsOf(a).frames_sent, 1u);
  EXPECT_EQ(bus.StatsOf(b).frames_received, 1u);
  EXPECT_EQ(bus.Stats().frames_delivered, 1u);
}

TEST(VirtualBus, LowestIdentifierWinsWhenQueuedSimultaneously) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  const int b = bus.Attach();
  const int rx = bus.Attach();
  const Frame high = MakeFrame(0x200, false, {1, 2, 3});
  const Frame low = MakeFrame(0x100, false, {4, 5, 6});
  ASSERT_TRUE(bus.Send(a, high, 0));
  ASSERT_TRUE(bus.Send(b, low, 0));
  bus.AdvanceTo(kNsPerMs);
  Frame f;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(t, Duration(low, kBit250k));
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(f.id, 0x200u);
  EXPECT_EQ(t, Duration(low, kBit250k) + Duration(high, kBit250k));
}

TEST(VirtualBus, StandardFrameWinsTieWithExtendedOfSameBaseId) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  const int b = bus.Attach();
  const int rx = bus.Attach();
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x123u << 18, true, {}), 0));  // same top 11 bits
  ASSERT_TRUE(bus.Send(b, MakeFrame(0x123, false, {}), 0));
  bus.AdvanceTo(kNsPerMs);
  Frame f;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_FALSE(f.extended);
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_TRUE(f.extended);
}

TEST(VirtualBus, ExtendedWithLowerBaseBeatsStandard) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  const int b = bus.Attach();
  const int rx = bus.Attach();
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x600, false, {0x01, 0x00, 0x00}), 0));
  ASSERT_TRUE(bus.Send(b, MakeFrame(0x0CAD1938, true, {0x80, 0x7D, 0xFD}), 0));
  bus.AdvanceTo(kNsPerMs);
  Frame f;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(f.id, 0x0CAD1938u);  // base 0x32B < 0x600
}

TEST(VirtualBus, FrameQueuedWhileBusBusyWaitsForTheEnd) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  const int b = bus.Attach();
  const int rx = bus.Attach();
  const Frame first = MakeFrame(0x7FF, false, {0, 0, 0, 0, 0, 0, 0, 0});
  const Frame urgent = MakeFrame(0x001, false, {});
  ASSERT_TRUE(bus.Send(a, first, 0));
  bus.AdvanceTo(10'000);  // `first` is on the wire; a lower id cannot preempt it
  ASSERT_TRUE(bus.Send(b, urgent, 10'000));
  bus.AdvanceTo(kNsPerMs);
  Frame f;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(f.id, 0x7FFu);
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(f.id, 0x001u);
  EXPECT_EQ(t, Duration(first, kBit250k) + Duration(urgent, kBit250k));
}

TEST(VirtualBus, IdleBusStartsAFrameWhenItIsSent) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  const int rx = bus.Attach();
  bus.AdvanceTo(5 * kNsPerMs);
  const Frame f0 = MakeFrame(0x105, false, {0x00, 0x80});
  ASSERT_TRUE(bus.Send(a, f0, 7 * kNsPerMs));  // queued for later than the bus time
  bus.AdvanceTo(6 * kNsPerMs);
  EXPECT_EQ(bus.RxPending(rx), 0u);
  bus.AdvanceTo(8 * kNsPerMs);
  Frame f;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(t, 7 * kNsPerMs + Duration(f0, kBit250k));
  // A send stamped in the past counts from the bus's present, never rewrites history.
  ASSERT_TRUE(bus.Send(a, f0, 0));
  bus.AdvanceTo(9 * kNsPerMs);
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(t, 8 * kNsPerMs + Duration(f0, kBit250k));
}

TEST(VirtualBus, TransmitQueueOverflowIsRefusedAndCounted) {
  VirtualBusParams p = Params250k();
  p.tx_queue_capacity = 2;
  VirtualBus bus(p);
  const int a = bus.Attach();
  bus.Attach();
  const Frame f = MakeFrame(0x100, false, {});
  EXPECT_TRUE(bus.Send(a, f, 0));
  EXPECT_TRUE(bus.Send(a, f, 0));
  EXPECT_FALSE(bus.Send(a, f, 0));
  EXPECT_EQ(bus.Stats().tx_overflows, 1u);
  EXPECT_EQ(bus.StatsOf(a).tx_overflows, 1u);
  EXPECT_EQ(bus.TxPending(a), 2u);
}

TEST(VirtualBus, ReceiveQueueOverflowDropsNewestAndCounts) {
  VirtualBusParams p = Params250k();
  p.rx_queue_capacity = 1;
  VirtualBus bus(p);
  const int a = bus.Attach();
  const int rx = bus.Attach();
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x100, false, {1}), 0));
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x101, false, {2}), 0));
  bus.AdvanceTo(kNsPerMs);
  EXPECT_EQ(bus.Stats().rx_overflows, 1u);
  EXPECT_EQ(bus.StatsOf(rx).rx_overflows, 1u);
  Frame f;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_FALSE(bus.Receive(rx, f, t));
}

TEST(VirtualBus, RejectsInvalidFrames) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  Frame f = MakeFrame(0x800, false, {});  // 12 bits in an 11-bit id
  EXPECT_FALSE(bus.Send(a, f, 0));
  f = MakeFrame(0x100, false, {});
  f.dlc = 9;
  EXPECT_FALSE(bus.Send(a, f, 0));
  EXPECT_EQ(bus.Stats().invalid_frames, 2u);
}

TEST(VirtualBus, HundredHertzEightByteMessageLoadsAbout6PercentAt250k) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  bus.Attach();
  const BusLoadSnapshot start = bus.Snapshot();
  AuxValveCommand cmd = AuxValveCommandFromSetPoint(125);
  for (int i = 0; i < 100; ++i) {
    const TimeNs t = TimeNs{i} * 10 * kNsPerMs;
    bus.AdvanceTo(t);
    ASSERT_TRUE(bus.Send(a, Encode(cmd, 0x19), t));
  }
  bus.AdvanceTo(kNsPerS);
  const double load = VirtualBus::LoadPct(start, bus.Snapshot());
  const Frame f = Encode(cmd, 0x19);
  EXPECT_DOUBLE_EQ(load, 100.0 * static_cast<double>(Duration(f, kBit250k)) / (10.0 * kNsPerMs));
  EXPECT_GT(load, 5.0);
  EXPECT_LT(load, 6.5);
}

TEST(VirtualBus, BusyTimeCountsTheElapsedPartOfAFrameOnTheWire) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x000, false, {}), 0));
  bus.AdvanceTo(100'000);
  EXPECT_EQ(bus.BusyNs(), 100'000);
  EXPECT_FALSE(bus.Idle());
  bus.AdvanceTo(kNsPerS);
  EXPECT_EQ(bus.BusyNs(), 212'000);
  EXPECT_TRUE(bus.Idle());
}

TEST(VirtualBus, FiveHundredKilobitHalvesTheFrameTime) {
  VirtualBusParams p;
  p.bit_rate_bps = 500'000;
  VirtualBus bus(p);
  EXPECT_EQ(bus.BitTimeNs(), 2'000);
  const int a = bus.Attach();
  const int rx = bus.Attach();
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x000, false, {}), 0));
  bus.AdvanceTo(kNsPerMs);
  Frame f;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, f, t));
  EXPECT_EQ(t, 106'000);
}

struct RecordingSink : FrameSink {
  void OnFrame(const Frame& frame, TimeNs timestamp, int channel) override {
    frames.push_back(frame);
    times.push_back(timestamp);
    channels.push_back(channel);
  }
  std::vector<Frame> frames;
  std::vector<TimeNs> times;
  std::vector<int> channels;
};

TEST(VirtualBus, SinkSeesEveryDeliveredFrameWithChannel) {
  VirtualBus bus(Params250k());
  RecordingSink sink;
  bus.AddSink(&sink);
  const int a = bus.Attach();
  const int b = bus.Attach();
  ASSERT_TRUE(bus.Send(a, MakeFrame(0x100, false, {}), 0));
  ASSERT_TRUE(bus.Send(b, MakeFrame(0x101, false, {}), 0));
  bus.AdvanceTo(kNsPerMs);
  ASSERT_EQ(sink.frames.size(), 2u);
  EXPECT_EQ(sink.frames[0].id, 0x100u);
  EXPECT_EQ(sink.channels[1], 2);
  EXPECT_LT(sink.times[0], sink.times[1]);
}

TEST(VirtualBus, DoesNotAllocateAfterAttach) {
  VirtualBus bus(Params250k());
  const int a = bus.Attach();
  const int b = bus.Attach();
  const Frame f =
      Encode(GuidanceSystemCommand{5.0, CurvatureCommandStatus::kIntendedForSteering}, 0x1C, 0x19);
  const long before = testing::AllocationCount();
  Frame got;
  TimeNs t = 0;
  for (int i = 0; i < 1000; ++i) {
    // Two ~0.6 ms frames every 2 ms: the queues never overflow.
    bus.Send(a, f, TimeNs{i} * 2 * kNsPerMs);
    bus.Send(b, f, TimeNs{i} * 2 * kNsPerMs);
    bus.AdvanceTo(TimeNs{i + 1} * 2 * kNsPerMs);
    while (bus.Receive(a, got, t)) {
    }
    while (bus.Receive(b, got, t)) {
    }
  }
  EXPECT_EQ(testing::AllocationCount(), before);
  EXPECT_EQ(bus.Stats().frames_delivered, 2000u);
}

TEST(VirtualBus, RejectsBadConfiguration) {
  VirtualBusParams p;
  p.bit_rate_bps = 300'000;  // 3333.3 ns per bit
  EXPECT_THROW(VirtualBus{p}, ConfigError);
  p.bit_rate_bps = 250'000;
  p.rx_queue_capacity = 0;
  EXPECT_THROW(VirtualBus{p}, ConfigError);
  p = VirtualBusParams{};
  p.max_ports = 1;
  VirtualBus bus(p);
  bus.Attach();
  EXPECT_THROW(bus.Attach(), ConfigError);
}

}  // namespace
}  // namespace ehsteer::can

namespace ehsteer::can {
namespace {

// The per-port length cache: a frame repeated bit for bit keeps its length, a frame that
// differs (other stuffing: no runs in its data) gets its own; every delivery is back to back.
TEST(VirtualBusBookkeeping, RepeatedAndChangedFramesTakeTheirOwnLength) {
  VirtualBus bus(Params250k());
  const int tx = bus.Attach();
  const int rx = bus.Attach();
  const Frame a = MakeFrame(0x105, false, {0x00, 0x00, 0x00, 0x00});
  const Frame b = MakeFrame(0x105, false, {0x55, 0x55, 0x55, 0x55});
  ASSERT_NE(FrameBitLength(a), FrameBitLength(b));  // the test needs two lengths
  const std::vector<Frame> sent{a, a, b, b, a};
  for (const Frame& f : sent) ASSERT_TRUE(bus.Send(tx, f, 0));
  bus.AdvanceTo(kNsPerS);
  TimeNs expected = 0;
  for (const Frame& f : sent) {
    Frame got;
    TimeNs t = 0;
    ASSERT_TRUE(bus.Receive(rx, got, t));
    expected += Duration(f, kBit250k);
    EXPECT_EQ(got, f);
    EXPECT_EQ(t, expected);
  }
  EXPECT_TRUE(bus.Idle());
}

// The bus idle, frames queued at different times: the earliest starts first whatever its
// identifier; frames queued while it is on the wire then contend by identifier.
TEST(VirtualBusBookkeeping, AnIdleBusStartsTheEarliestFrameThenArbitrates) {
  VirtualBus bus(Params250k());
  const int p0 = bus.Attach();
  const int p1 = bus.Attach();
  const int p2 = bus.Attach();
  const int rx = bus.Attach();
  const Frame high = MakeFrame(0x700, false, {1});
  const Frame mid = MakeFrame(0x300, false, {2});
  const Frame low = MakeFrame(0x100, false, {3});
  ASSERT_TRUE(bus.Send(p2, high, 10'000));  // alone at 10 us
  ASSERT_TRUE(bus.Send(p0, mid, 20'000));   // both while `high` is on the wire
  ASSERT_TRUE(bus.Send(p1, low, 30'000));
  bus.AdvanceTo(kNsPerS);
  Frame got;
  TimeNs t = 0;
  ASSERT_TRUE(bus.Receive(rx, got, t));
  EXPECT_EQ(got, high);
  EXPECT_EQ(t, 10'000 + Duration(high, kBit250k));
  ASSERT_TRUE(bus.Receive(rx, got, t));
  EXPECT_EQ(got, low);
  ASSERT_TRUE(bus.Receive(rx, got, t));
  EXPECT_EQ(got, mid);
  EXPECT_EQ(t, 10'000 + Duration(high, kBit250k) + Duration(low, kBit250k) + Duration(mid, kBit250k));
}

}  // namespace
}  // namespace ehsteer::can
