#include "can/udp_bus.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "can/messages.h"
#include "can/test/test_frames.h"
#include "can/transport.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

using test::Describe;
using test::MakeFrame;
using Bytes = std::vector<std::uint8_t>;

Bytes EncodeOne(const Frame& f, std::uint8_t sequence) {
  std::array<std::uint8_t, kCannelloniMaxSingleFrameBytes> buf{};
  const std::size_t n = EncodeCannelloni(std::span<const Frame>(&f, 1), sequence, buf);
  return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
}

/// Receive with a deadline: datagrams on loopback arrive within microseconds, but the test
/// must not depend on the scheduler.
bool ReceiveWithin(UdpBusPort& port, Frame& frame, TimeNs& stamp, int max_ms = 1000) {
  for (int i = 0; i < max_ms; ++i) {
    if (port.Receive(frame, stamp)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

/// Two ports on kernel-chosen loopback ports that know each other.
struct Pair {
  Pair() {
    std::string error;
    a = UdpBusPort::Open(UdpBusParams{}, &error);
    EXPECT_NE(a, nullptr) << error;
    b = UdpBusPort::Open(
        UdpBusParams{.host = "127.0.0.1", .local_port = 0, .peer_ports = {a->LocalPort()}}, &error);
    EXPECT_NE(b, nullptr) << error;
    a->AddPeer(b->LocalPort());
  }
  std::unique_ptr<UdpBusPort> a;
  std::unique_ptr<UdpBusPort> b;
};

/// A plain UDP socket on loopback to inject hand-made datagrams.
class RawSender {
 public:
  RawSender() : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local), 0);
  }
  ~RawSender() { ::close(fd_); }
  RawSender(const RawSender&) = delete;
  RawSender& operator=(const RawSender&) = delete;
  void SendTo(std::uint16_t port, const Bytes& bytes) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
    ASSERT_EQ(
        ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
        static_cast<ssize_t>(bytes.size()));
  }
  std::uint16_t Port() const {
    sockaddr_in local{};
    socklen_t len = sizeof local;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len);
    return ntohs(local.sin_port);
  }

 private:
  int fd_;
};

// ---------------------------------------------------------------------------------------------
// Wire format

TEST(CannelloniEncoder, ExtendedFrameBytesAreTheDocumentedOnes) {
  const Frame f = MakeFrame(0x18EEFF19, true, {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08});
  const Bytes expected{0x02, 0x00, 0x07, 0x00, 0x01,                     // header
                       0x98, 0xEE, 0xFF, 0x19, 0x08,                     // id | EFF, len
                       0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08};  // data
  EXPECT_EQ(EncodeOne(f, 7), expected);
}

TEST(CannelloniEncoder, StandardFrameBytesAreTheDocumentedOnes) {
  const Frame f = MakeFrame(0x600, false, {0x01, 0x10, 0x27});
  const Bytes expected{0x02, 0x00, 0xFF, 0x00, 0x01, 0x00, 0x00,
                       0x06, 0x00, 0x03, 0x01, 0x10, 0x27};
  EXPECT_EQ(EncodeOne(f, 0xFF), expected);
  const Bytes empty{0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x07, 0xFF, 0x00};
  EXPECT_EQ(EncodeOne(MakeFrame(0x7FF, false, {}), 0), empty);
}

TEST(CannelloniEncoder, RefusesInvalidFramesAndSmallBuffers) {
  std::array<std::uint8_t, 64> buf{};
  Frame wide = MakeFrame(0x800, false, {});
  EXPECT_EQ(EncodeCannelloni(std::span<const Frame>(&wide, 1), 0, buf), 0u);
  Frame long_dlc = MakeFrame(0x100, false, {});
  long_dlc.dlc = 9;
  EXPECT_EQ(EncodeCannelloni(std::span<const Frame>(&long_dlc, 1), 0, buf), 0u);
  const Frame ok = MakeFrame(0x100, false, {1, 2});
  EXPECT_EQ(EncodeCannelloni(std::span<const Frame>(&ok, 1), 0, std::span(buf).first(11)), 0u);
  EXPECT_EQ(EncodeCannelloni(std::span<const Frame>(&ok, 1), 0, std::span(buf).first(12)), 12u);
}

TEST(CannelloniReader, YieldsEveryFrameOfAnAggregatedDatagram) {
  const std::vector<Frame> frames{MakeFrame(0x105, false, {0x00, 0x80}),
                                  MakeFrame(0x0CAD1938, true, {1, 2, 3}),
                                  MakeFrame(0x001, false, {})};
  std::array<std::uint8_t, 128> buf{};
  const std::size_t n = EncodeCannelloni(frames, 42, buf);
  ASSERT_EQ(n, 5u + (5 + 2) + (5 + 3) + 5);
  CannelloniReader reader;
  ASSERT_TRUE(reader.Parse(std::span(buf).first(n))) << reader.reason();
  EXPECT_EQ(reader.sequence(), 42);
  EXPECT_EQ(reader.count(), 3);
  std::vector<Frame> got;
  Frame f;
  while (reader.Next(f)) got.push_back(f);
  EXPECT_EQ(got, frames);
}

TEST(CannelloniReader, SkipsCanFdRemoteAndErrorEntriesButKeepsTheRest) {
  const Bytes header{0x02, 0x00, 0x01, 0x00, 0x04};
  const Bytes fd{0x00, 0x00, 0x01, 0x23, 0x82, 0x01, 0xAA, 0xBB};  // len 2 | 0x80, flags, data
  const Bytes remote{0x40, 0x00, 0x06, 0x00, 0x03};                // RTR 0x600 dlc 3, no data
  const Bytes error{0x20, 0x00, 0x00, 0x40, 0x08, 0, 0, 0, 0, 0, 0, 0, 0};  // bus-off
  const Bytes data{0x00, 0x00, 0x01, 0x05, 0x02, 0x00, 0x80};               // 0x105 [00 80]
  Bytes datagram;
  for (const Bytes* part : {&header, &fd, &remote, &error, &data}) {
    datagram.insert(datagram.end(), part->begin(), part->end());
  }
  CannelloniReader reader;
  ASSERT_TRUE(reader.Parse(datagram)) << reader.reason();
  EXPECT_EQ(reader.unsupported(), 3);
  Frame f;
  ASSERT_TRUE(reader.Next(f));
  EXPECT_EQ(f, MakeFrame(0x105, false, {0x00, 0x80})) << Describe(f);
  EXPECT_FALSE(reader.Next(f));
}

TEST(CannelloniReader, RejectsMalformedDatagramsWithAReason) {
  const Frame good = MakeFrame(0x105, false, {0x00, 0x80});
  const Bytes ok = EncodeOne(good, 0);
  struct Case {
    const char* name;
    Bytes bytes;
  };
  std::vector<Case> cases{
      {"empty", {}},
      {"short header", {0x02, 0x00, 0x00, 0x00}},
      {"version 1", {0x01, 0x00, 0x00, 0x00, 0x00}},
      {"op code ACK", {0x02, 0x01, 0x00, 0x00, 0x00}},
      {"count 2, one entry", {0x02, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x01, 0x05, 0x00}},
      {"truncated data", {0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x01, 0x05, 0x02, 0x00}},
      {"classic len 9",
       {0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x01, 0x05, 0x09, 1, 2, 3, 4, 5, 6, 7, 8, 9}},
      {"standard id 12 bits", {0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x08, 0x00, 0x00}},
      {"trailing byte",
       [&] {
         Bytes b = ok;
         b.push_back(0x00);
         return b;
       }()},
  };
  CannelloniReader reader;
  for (const Case& c : cases) {
    EXPECT_FALSE(reader.Parse(c.bytes)) << c.name;
    EXPECT_STRNE(reader.reason(), "") << c.name;
    Frame f;
    EXPECT_FALSE(reader.Next(f)) << c.name;
  }
  EXPECT_TRUE(reader.Parse(ok));
  EXPECT_TRUE(reader.Parse(Bytes{0x02, 0x00, 0x09, 0x00, 0x00})) << "count 0 is a valid no-op";
}

// ---------------------------------------------------------------------------------------------
// Ports

TEST(UdpBusPort, TwoPortsExchangeFramesBothWaysByteExact) {
  Pair p;
  ASSERT_TRUE(p.a && p.b);
  const std::vector<Frame> a_to_b{
      Encode(AddressClaimed{}, 0x19), MakeFrame(0x600, false, {0x01, 0x10, 0x27}),
      MakeFrame(0x105, false, {}), MakeFrame(0x1FFFFFFF, true, {0xFF, 0x00, 0xFF, 0x00})};
  const std::vector<Frame> b_to_a{MakeFrame(0x0CFE3080, true, {0x7D, 0xFF, 0x31}),
                                  MakeFrame(0x000, false, {1, 2, 3, 4, 5, 6, 7, 8})};
  const TimeNs before = MonotonicNowNs();
  for (const Frame& f : a_to_b) ASSERT_TRUE(p.a->Send(f, 0));
  for (const Frame& f : b_to_a) ASSERT_TRUE(p.b->Send(f, 0));

  Frame got;
  TimeNs stamp = 0;
  TimeNs last = before;
  for (const Frame& f : a_to_b) {
    ASSERT_TRUE(ReceiveWithin(*p.b, got, stamp));
    EXPECT_EQ(got, f) << Describe(got) << " vs " << Describe(f);
    EXPECT_GE(stamp, last);
    last = stamp;
  }
  for (const Frame& f : b_to_a) {
    ASSERT_TRUE(ReceiveWithin(*p.a, got, stamp));
    EXPECT_EQ(got, f) << Describe(got) << " vs " << Describe(f);
  }
  EXPECT_LE(stamp, MonotonicNowNs());
  EXPECT_FALSE(p.a->Receive(got, stamp)) << "own frames do not come back";
  EXPECT_FALSE(p.b->Receive(got, stamp));
  EXPECT_EQ(p.a->Stats().frames_sent, 4u);
  EXPECT_EQ(p.b->Stats().frames_received, 4u);
  EXPECT_EQ(p.a->Stats().frames_received, 2u);
  EXPECT_EQ(p.b->Stats().sequence_gaps, 0u);
}

TEST(UdpBusPort, SendsEachFrameToEveryPeer) {
  std::string error;
  auto b = UdpBusPort::Open({}, &error);
  auto c = UdpBusPort::Open({}, &error);
  ASSERT_TRUE(b && c) << error;
  auto a = UdpBusPort::Open(
      UdpBusParams{
          .host = "localhost", .local_port = 0, .peer_ports = {b->LocalPort(), c->LocalPort()}},
      &error);
  ASSERT_NE(a, nullptr) << error;
  b->AddPeer(a->LocalPort());  // a receiver hears only its configured peers
  c->AddPeer(a->LocalPort());
  const Frame f = MakeFrame(0x18EAFF38, true, {0x00, 0xEE, 0x00});
  ASSERT_TRUE(a->Send(f, 0));
  EXPECT_EQ(a->Stats().datagrams_sent, 2u);
  for (UdpBusPort* port : {b.get(), c.get()}) {
    Frame got;
    TimeNs stamp = 0;
    ASSERT_TRUE(ReceiveWithin(*port, got, stamp));
    EXPECT_EQ(got, f);
  }
}

TEST(UdpBusPort, MalformedDatagramIsCountedAndDropped) {
  Pair p;
  ASSERT_TRUE(p.a && p.b);
  RawSender raw;
  p.b->AddPeer(raw.Port());
  raw.SendTo(p.b->LocalPort(), Bytes{0x02, 0x00, 0x00, 0x00, 0x01, 0x00});  // truncated
  raw.SendTo(p.b->LocalPort(), Bytes{0x07, 0x00, 0x00, 0x00, 0x00});        // version 7
  const Frame f = MakeFrame(0x600, false, {0x01, 0x00, 0x00});
  ASSERT_TRUE(p.a->Send(f, 0));
  Frame got;
  TimeNs stamp = 0;
  ASSERT_TRUE(ReceiveWithin(*p.b, got, stamp));
  EXPECT_EQ(got, f);
  EXPECT_EQ(p.b->Stats().malformed_datagrams, 2u);
  EXPECT_STREQ(p.b->Stats().last_malformed_reason, "version is not 2");
  EXPECT_EQ(p.b->Stats().frames_received, 1u);
}

TEST(UdpBusPort, AFloodOfGarbageCannotStallOneReceiveCall) {
  Pair p;
  ASSERT_TRUE(p.a && p.b);
  RawSender raw;
  p.b->AddPeer(raw.Port());
  for (int i = 0; i < UdpBusPort::kMaxDatagramsPerReceive + 5; ++i) {
    raw.SendTo(p.b->LocalPort(), Bytes{0xEE});
  }
  ASSERT_TRUE(p.a->Send(MakeFrame(0x105, false, {0x00, 0x80}), 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  Frame got;
  TimeNs stamp = 0;
  EXPECT_FALSE(p.b->Receive(got, stamp)) << "the first call gives up after the limit";
  EXPECT_EQ(p.b->Stats().malformed_datagrams,
            static_cast<std::uint64_t>(UdpBusPort::kMaxDatagramsPerReceive));
  ASSERT_TRUE(ReceiveWithin(*p.b, got, stamp));
  EXPECT_EQ(got, MakeFrame(0x105, false, {0x00, 0x80}));
}

// A local process that is not a configured peer sent Target Angle frames to the ECU's port and
// the ECU followed them. Now they are dropped before parsing and counted.
TEST(UdpBusPort, DatagramsFromAProcessThatIsNotAPeerAreDroppedAndCounted) {
  Pair p;
  ASSERT_TRUE(p.a && p.b);
  RawSender intruder;  // loopback, valid cannelloni, but its port is nobody's peer
  const Frame target = MakeFrame(0x600, false, {0x01, 0x20, 0x4E});
  for (int i = 0; i < 10; ++i) intruder.SendTo(p.b->LocalPort(), EncodeOne(target, static_cast<std::uint8_t>(i)));
  const Frame f = MakeFrame(0x105, false, {0x00, 0x80});
  ASSERT_TRUE(p.a->Send(f, 0));
  Frame got;
  TimeNs stamp = 0;
  ASSERT_TRUE(ReceiveWithin(*p.b, got, stamp));
  EXPECT_EQ(got, f) << "only the peer's frame is delivered";
  EXPECT_FALSE(p.b->Receive(got, stamp));
  EXPECT_EQ(p.b->Stats().unknown_source_datagrams, 10u);
  EXPECT_EQ(p.b->Stats().last_unknown_source_port, intruder.Port());
  EXPECT_EQ(p.b->Stats().frames_received, 1u);
  EXPECT_EQ(p.b->Stats().malformed_datagrams, 0u);
  EXPECT_EQ(ReceiveCountersText(*p.b), "rx-rejected 10 (not a peer) rx-malformed 0");
}

TEST(UdpBusPort, APeerPortIsNotEnoughFromAnotherLoopbackAddress) {
  // The peer is 127.0.0.1:<port>; the same port number on 127.0.0.2 is someone else.
  std::string error;
  RawSender peer;
  auto port = UdpBusPort::Open(
      UdpBusParams{.host = "127.0.0.1", .local_port = 0, .peer_ports = {peer.Port()}}, &error);
  ASSERT_NE(port, nullptr) << error;
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in other{};
  other.sin_family = AF_INET;
  other.sin_addr.s_addr = htonl(0x7F000002);  // 127.0.0.2
  other.sin_port = htons(peer.Port());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&other), sizeof other), 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(port->LocalPort());
  const Bytes d = EncodeOne(MakeFrame(0x600, false, {1, 2, 3}), 0);
  ASSERT_EQ(::sendto(fd, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
            static_cast<ssize_t>(d.size()));
  ::close(fd);
  Frame got;
  TimeNs stamp = 0;
  EXPECT_FALSE(ReceiveWithin(*port, got, stamp, 50));
  EXPECT_EQ(port->Stats().unknown_source_datagrams, 1u);
}

TEST(UdpBusPort, CountsSequenceGapsFromAKnownPeer) {
  std::string error;
  RawSender raw;
  auto port = UdpBusPort::Open(
      UdpBusParams{.host = "127.0.0.1", .local_port = 0, .peer_ports = {raw.Port()}}, &error);
  ASSERT_NE(port, nullptr) << error;
  const Frame f = MakeFrame(0x105, false, {0x00, 0x80});
  raw.SendTo(port->LocalPort(), EncodeOne(f, 254));
  raw.SendTo(port->LocalPort(), EncodeOne(f, 255));
  raw.SendTo(port->LocalPort(), EncodeOne(f, 0));  // wraps: no gap
  raw.SendTo(port->LocalPort(), EncodeOne(f, 3));  // 1 and 2 lost
  Frame got;
  TimeNs stamp = 0;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(ReceiveWithin(*port, got, stamp)) << i;
  EXPECT_EQ(port->Stats().sequence_gaps, 1u);
}

TEST(UdpBusPort, SendingToAPeerThatIsNotRunningIsNotAnError) {
  std::string error;
  auto probe = UdpBusPort::Open({}, &error);
  ASSERT_NE(probe, nullptr) << error;
  const std::uint16_t silent = probe->LocalPort();
  probe.reset();  // nobody listens there any more
  auto a = UdpBusPort::Open(
      UdpBusParams{.host = "127.0.0.1", .local_port = 0, .peer_ports = {silent}}, &error);
  ASSERT_NE(a, nullptr) << error;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(a->Send(MakeFrame(0x105, false, {0, 0x80}), 0));
  Frame got;
  TimeNs stamp = 0;
  EXPECT_FALSE(a->Receive(got, stamp));
  EXPECT_EQ(a->Stats().rx_errors, 0u);
  EXPECT_EQ(a->Stats().send_errors, 0u);
}

TEST(UdpBusPort, InvalidFrameIsRefusedAndCounted) {
  Pair p;
  ASSERT_TRUE(p.a && p.b);
  Frame f = MakeFrame(0x100, false, {});
  f.dlc = 9;
  EXPECT_FALSE(p.a->Send(f, 0));
  EXPECT_FALSE(p.a->Send(MakeFrame(0x800, false, {}), 0));
  EXPECT_EQ(p.a->Stats().tx_invalid, 2u);
  EXPECT_EQ(p.a->Stats().datagrams_sent, 0u);
}

// ---------------------------------------------------------------------------------------------
// Loopback only

TEST(UdpBusPort, BindsOnlyToLoopback) {
  Pair p;
  ASSERT_TRUE(p.a && p.b);
  EXPECT_EQ(p.a->LocalAddress(), "127.0.0.1");
  EXPECT_EQ(p.b->LocalAddress(), "127.0.0.1");
  std::string error;
  auto other = UdpBusPort::Open(
      UdpBusParams{.host = "127.0.0.2", .local_port = 0, .peer_ports = {}}, &error);
  ASSERT_NE(other, nullptr) << error;  // the whole 127/8 is loopback on Linux
  EXPECT_EQ(other->LocalAddress(), "127.0.0.2");
}

TEST(UdpBusConfig, RejectsEveryNonLoopbackHost) {
  for (const char* host : {"0.0.0.0", "192.168.0.3", "10.0.0.1", "255.255.255.255", "::1",
                           "example.com", "", "128.0.0.1"}) {
    EXPECT_THROW(ParseLoopbackHost("udp.host", host), ConfigError) << host;
    std::string error;
    EXPECT_THROW(
        UdpBusPort::Open(UdpBusParams{.host = host, .local_port = 0, .peer_ports = {}}, &error),
        ConfigError)
        << host;
  }
  EXPECT_EQ(ntohl(ParseLoopbackHost("udp.host", "localhost").s_addr), INADDR_LOOPBACK);
  try {
    ParseLoopbackHost("udp.host", "192.168.0.3");
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("udp.host = 192.168.0.3"), std::string::npos) << e.what();
  }
}

TEST(UdpBusConfig, RejectsBadPeers) {
  std::string error;
  auto a = UdpBusPort::Open({}, &error);
  ASSERT_NE(a, nullptr) << error;
  EXPECT_THROW(a->AddPeer(0), ConfigError);
  EXPECT_THROW(a->AddPeer(a->LocalPort()), ConfigError);
  a->AddPeer(40000);
  EXPECT_THROW(a->AddPeer(40000), ConfigError);
}

TEST(UdpBusPort, APortInUseFailsAtOpenWithTheReason) {
  std::string error;
  auto a = UdpBusPort::Open({}, &error);
  ASSERT_NE(a, nullptr) << error;
  auto b = UdpBusPort::Open(
      UdpBusParams{.host = "127.0.0.1", .local_port = a->LocalPort(), .peer_ports = {}}, &error);
  EXPECT_EQ(b, nullptr);
  EXPECT_NE(error.find("bind"), std::string::npos) << error;
}

// ---------------------------------------------------------------------------------------------
// Transport factory

TEST(TransportSpec, ParsesSocketCanAndUdpSpecs) {
  const TransportSpec s = ParseTransportSpec("socketcan:vcan0");
  EXPECT_EQ(s.kind, TransportSpec::Kind::kSocketCan);
  EXPECT_EQ(s.socketcan.interface, "vcan0");
  const TransportSpec u = ParseTransportSpec("udp:127.0.0.1:20000,20001,20002");
  EXPECT_EQ(u.kind, TransportSpec::Kind::kUdp);
  EXPECT_EQ(u.udp.host, "127.0.0.1");
  EXPECT_EQ(u.udp.local_port, 20000);
  EXPECT_EQ(u.udp.peer_ports, (std::vector<std::uint16_t>{20001, 20002}));
  EXPECT_EQ(ParseTransportSpec("udp:localhost:1,2").udp.host, "localhost");
}

TEST(TransportSpec, RejectsMalformedSpecsNamingTheValue) {
  for (const char* spec :
       {"", "can0", "virtual", "socketcan:", "socketcan:a_very_long_interface_name",
        "udp:", "udp:127.0.0.1", "udp:127.0.0.1:20000", "udp:127.0.0.1:20000,", "udp:127.0.0.1:0,1",
        "udp:127.0.0.1:20000,70000", "udp:127.0.0.1:abc,1", "udp:127.0.0.1:1,+2",
        "udp:192.168.0.3:20000,20001", "udp:0.0.0.0:20000,20001", "udp::20000,20001"}) {
    try {
      ParseTransportSpec(spec);
      ADD_FAILURE() << "accepted " << spec;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string("bus = ") + spec, 0), 0u) << e.what();
    }
  }
}

TEST(TransportSpec, OpensAUdpBusPortAndReportsABusyPort) {
  std::string error;
  auto holder = UdpBusPort::Open({}, &error);
  ASSERT_NE(holder, nullptr) << error;
  const std::string busy = fmt::format("udp:127.0.0.1:{},{}", holder->LocalPort(), 20001);
  EXPECT_EQ(OpenTransport(busy, &error), nullptr);
  EXPECT_NE(error.find("bind"), std::string::npos) << error;

  // A free port: the kernel's pick, released just before; retried if someone takes it.
  std::unique_ptr<CanPort> port;
  for (int attempt = 0; attempt < 5 && !port; ++attempt) {
    std::uint16_t free_port = 0;
    {
      auto probe = UdpBusPort::Open({}, &error);
      ASSERT_NE(probe, nullptr) << error;
      free_port = probe->LocalPort();
    }
    port =
        OpenTransport(fmt::format("udp:127.0.0.1:{},{}", free_port, holder->LocalPort()), &error);
  }
  ASSERT_NE(port, nullptr) << error;
  holder->AddPeer(dynamic_cast<UdpBusPort&>(*port).LocalPort());
  const Frame f = MakeFrame(0x600, false, {0x01, 0x10, 0x27});
  ASSERT_TRUE(port->Send(f, 0));
  Frame got;
  TimeNs stamp = 0;
  ASSERT_TRUE(ReceiveWithin(*holder, got, stamp));
  EXPECT_EQ(got, f);
}

}  // namespace
}  // namespace ehsteer::can
