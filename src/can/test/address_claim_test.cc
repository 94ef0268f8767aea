#include "can/address_claim.h"

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <vector>

#include "can/can_port.h"
#include "can/frame_sink.h"
#include "can/j1939.h"
#include "can/messages.h"
#include "can/virtual_bus.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

using State = AddressClaimer::State;

constexpr TimeNs kStepNs = 100 * kNsPerUs;  // simulation step: fine against 250 ms
constexpr std::uint8_t kContested = 0x80;
constexpr std::uint32_t kDataPgn = 65072;  // Auxiliary Valve Command, a "normal" frame

Name MakeName(std::uint32_t identity, bool self_configurable) {
  Name n;
  n.identity_number = identity;
  n.manufacturer_code = 0x123;
  n.function = 0x81;
  n.device_class = 4;
  n.self_configurable_address = self_configurable;
  return n;
}

struct Delivered {
  Frame frame;
  TimeNs time;
};

class Recorder : public FrameSink {
 public:
  void OnFrame(const Frame& frame, TimeNs timestamp, int /*channel*/) override {
    frames.push_back({frame, timestamp});
  }
  std::vector<Delivered> frames;
};

/// A node as an application would write it: claims, feeds every frame to the claimer, and
/// sends its periodic data frame only when CanSend says so.
struct Node {
  Node(VirtualBus& bus, const Name& name, std::uint8_t preferred)
      : port(bus), claimer(name, preferred, port) {}
  void Step(TimeNs now) {
    Frame f;
    TimeNs t = 0;
    while (port.Receive(f, t)) claimer.OnFrame(f, t);
    if (!started && start_at >= 0 && now >= start_at) {
      claimer.Start(now);
      started = true;
    }
    claimer.Tick(now);
    if (send_data && claimer.CanSend(now) && now >= next_data) {
      Frame data = MakeData(claimer.address());
      if (port.Send(data, now)) data_sent_at.push_back(now);
      next_data = now + 10 * kNsPerMs;
    }
  }
  static Frame MakeData(std::uint8_t source) {
    Frame f;
    f.id = ComposeId(3, kDataPgn, source);
    f.extended = true;
    f.dlc = 8;
    return f;
  }
  VirtualBusPort port;
  AddressClaimer claimer;
  TimeNs start_at = -1;  ///< < 0: never
  bool started = false;
  bool send_data = false;
  TimeNs next_data = 0;
  std::vector<TimeNs> data_sent_at;
};

class AddressClaimTest : public ::testing::Test {
 protected:
  AddressClaimTest() : bus_(VirtualBusParams{}) { bus_.AddSink(&recorder_); }

  Node& Add(const Name& name, std::uint8_t preferred, TimeNs start_at = -1) {
    nodes_.push_back(std::make_unique<Node>(bus_, name, preferred));
    nodes_.back()->start_at = start_at;
    return *nodes_.back();
  }
  void RunUntil(TimeNs end) {
    for (; now_ <= end; now_ += kStepNs) {
      bus_.AdvanceTo(now_);
      for (auto& n : nodes_) n->Step(now_);
    }
  }
  /// Address Claimed frames on the bus carrying `name`, in order.
  std::vector<Delivered> ClaimsOf(const Name& name) const {
    std::vector<Delivered> out;
    for (const Delivered& d : recorder_.frames) {
      const auto c = DecodeAddressClaimed(d.frame);
      if (c && c.value.name == name) out.push_back(d);
    }
    return out;
  }

  VirtualBus bus_;
  Recorder recorder_;
  std::vector<std::unique_ptr<Node>> nodes_;
  TimeNs now_ = 0;
};

TEST(CannotClaimDelay, IsDeterministicWithinZeroTo153MsAndDependsOnTheName) {
  std::set<TimeNs> seen;
  for (std::uint32_t id = 0; id < 64; ++id) {
    const TimeNs d = CannotClaimDelayNs(MakeName(id, false));
    EXPECT_EQ(d, CannotClaimDelayNs(MakeName(id, false)));
    EXPECT_GE(d, 0);
    EXPECT_LE(d, 153 * kNsPerMs);
    EXPECT_EQ(d % kCannotClaimDelayStepNs, 0);
    seen.insert(d);
  }
  EXPECT_GT(seen.size(), 40u) << "64 NAMEs should spread over the 256 delay steps";
}

TEST(AddressClaimerConfig, RejectsNullAndGlobalPreferredAddressesAndBadNames) {
  VirtualBus bus{VirtualBusParams{}};
  VirtualBusPort port(bus);
  EXPECT_THROW(AddressClaimer(MakeName(1, false), 254, port), ConfigError);
  EXPECT_THROW(AddressClaimer(MakeName(1, false), 255, port), ConfigError);
  try {
    AddressClaimer(MakeName(1, false), 254, port);
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("preferred_address = 254"), std::string::npos) << e.what();
  }
  Name bad = MakeName(1, false);
  bad.identity_number = 1u << 21;  // 22 bits
  EXPECT_THROW(AddressClaimer(bad, 0x80, port), ConfigError);
  EXPECT_NO_THROW(AddressClaimer(MakeName(1, false), 253, port));
}

TEST_F(AddressClaimTest, FirstFrameIsTheClaimAndCanSendWaits250Ms) {
  const Name name = MakeName(7, false);
  Node& a = Add(name, 0x19);  // started by hand below
  EXPECT_EQ(a.claimer.state(), State::kIdle);
  EXPECT_EQ(a.claimer.address(), kNullAddress);
  EXPECT_FALSE(a.claimer.CanSend(0));
  a.claimer.Start(0);
  a.started = true;
  EXPECT_EQ(a.claimer.state(), State::kClaiming);
  EXPECT_EQ(a.claimer.address(), 0x19);
  EXPECT_FALSE(a.claimer.CanSend(kContentionTimeNs - 1));
  EXPECT_TRUE(a.claimer.CanSend(kContentionTimeNs));
  RunUntil(300 * kNsPerMs);
  EXPECT_EQ(a.claimer.state(), State::kClaimed);
  const auto claims = ClaimsOf(name);
  ASSERT_EQ(claims.size(), 1u);
  EXPECT_EQ(claims[0].frame.id, ComposeId(6, kAddressClaimedPgn, 0x19, kGlobalAddress));
  EXPECT_EQ(claims[0].frame.id, 0x18EEFF19u);
}

TEST_F(AddressClaimTest, NoNodeSendsANonClaimFrameBeforeItsContentionTimeElapsed) {
  Node& a = Add(MakeName(1, false), kContested, 0);
  Node& b = Add(MakeName(2, true), kContested, 5 * kNsPerMs);  // loses, moves
  Node& c = Add(MakeName(3, false), 0x1C, 7 * kNsPerMs);
  for (auto* n : {&a, &b, &c}) n->send_data = true;
  RunUntil(1000 * kNsPerMs);

  // Per source address: the first frame on the wire is an Address Claimed, and the first data
  // frame goes out at least 250 ms after the last claim for that address began the window.
  for (Node* n : {&a, &b, &c}) {
    ASSERT_EQ(n->claimer.state(), State::kClaimed);
    const std::uint8_t sa = n->claimer.address();
    bool seen_claim = false;
    TimeNs claim_start = -1;
    for (const Delivered& d : recorder_.frames) {
      if (SourceOf(d.frame.id) != sa) continue;
      if (PgnOf(d.frame.id) == kAddressClaimedPgn) {
        if (!seen_claim) claim_start = d.time;
        seen_claim = true;
        continue;
      }
      ASSERT_TRUE(seen_claim) << "data from SA " << int{sa} << " before any claim";
      EXPECT_GE(d.time, claim_start + kContentionTimeNs);
    }
    ASSERT_FALSE(n->data_sent_at.empty());
  }
  // The loser's data only uses its new address.
  EXPECT_NE(b.claimer.address(), kContested);
}

TEST_F(AddressClaimTest, LowerNameKeepsTheAddressAndNonSelfConfigurableLoserCannotClaim) {
  const Name low = MakeName(10, false);
  const Name high = MakeName(20, false);
  Node& a = Add(low, kContested, 0);
  Node& b = Add(high, kContested, 1 * kNsPerMs);
  b.send_data = true;
  RunUntil(600 * kNsPerMs);

  EXPECT_EQ(a.claimer.state(), State::kClaimed);
  EXPECT_EQ(a.claimer.address(), kContested);
  EXPECT_EQ(b.claimer.state(), State::kCannotClaim);
  EXPECT_EQ(b.claimer.address(), kNullAddress);
  EXPECT_FALSE(b.claimer.CanSend(now_));
  EXPECT_TRUE(b.data_sent_at.empty());

  // The winner re-sent its claim after hearing the contender.
  const auto a_claims = ClaimsOf(low);
  ASSERT_EQ(a_claims.size(), 2u);
  for (const auto& d : a_claims) EXPECT_EQ(SourceOf(d.frame.id), kContested);

  // The loser: its claim from 0x80, then Cannot Claim from 0xFE after its NAME's delay.
  const auto b_claims = ClaimsOf(high);
  ASSERT_EQ(b_claims.size(), 2u);
  EXPECT_EQ(SourceOf(b_claims[0].frame.id), kContested);
  EXPECT_EQ(SourceOf(b_claims[1].frame.id), kNullAddress);
  EXPECT_EQ(DestinationOf(b_claims[1].frame.id), kGlobalAddress);
  // b heard a's first claim while idle; a heard b's claim and re-sent; b lost when that
  // re-sent claim was delivered.
  const TimeNs lost_at = a_claims[1].time;
  const TimeNs delay = CannotClaimDelayNs(high);
  const TimeNs frame_ns = 160 * bus_.BitTimeNs();  // longest 8-byte extended frame
  EXPECT_GE(b_claims[1].time, lost_at + delay);
  EXPECT_LE(b_claims[1].time, lost_at + delay + kStepNs + frame_ns);
  EXPECT_EQ(b.claimer.Stats().contentions_lost, 1u);
  EXPECT_EQ(a.claimer.Stats().contentions_won, 1u);
}

TEST_F(AddressClaimTest, SelfConfigurableLoserMovesToTheFirstFreeDynamicAddress) {
  const Name low = MakeName(10, false);
  const Name dynamic = MakeName(5, true);  // bit 63 set: numerically higher than `low`
  ASSERT_TRUE(NameWins(low, dynamic));
  Node& a = Add(low, kContested, 0);
  Node& b = Add(dynamic, kContested, 1 * kNsPerMs);
  b.send_data = true;
  RunUntil(800 * kNsPerMs);

  EXPECT_EQ(a.claimer.address(), kContested);
  EXPECT_EQ(b.claimer.state(), State::kClaimed);
  // 0x80 = 128 is lost, so the next one in 128..247 is 129.
  EXPECT_EQ(b.claimer.address(), 129);
  const auto b_claims = ClaimsOf(dynamic);
  ASSERT_EQ(b_claims.size(), 2u);
  EXPECT_EQ(SourceOf(b_claims[1].frame.id), 129);
  ASSERT_FALSE(b.data_sent_at.empty());
  // The window opens when the claim is queued, one frame time before it is delivered.
  EXPECT_GE(b.data_sent_at.front(), b_claims[1].time + kContentionTimeNs - 1 * kNsPerMs);
  EXPECT_TRUE(b.claimer.AddressTaken(kContested));
}

TEST_F(AddressClaimTest, SelfConfigurableLoserSkipsAddressesItHasSeenClaimed) {
  Node& holder = Add(MakeName(1, false), 129, 0);
  Node& a = Add(MakeName(10, false), kContested, 2 * kNsPerMs);
  Node& b = Add(MakeName(5, true), kContested, 4 * kNsPerMs);
  RunUntil(800 * kNsPerMs);
  EXPECT_EQ(holder.claimer.address(), 129);
  EXPECT_EQ(a.claimer.address(), kContested);
  EXPECT_EQ(b.claimer.address(), 130);
  EXPECT_EQ(b.claimer.state(), State::kClaimed);
}

TEST_F(AddressClaimTest, LowerNameWinsEvenAgainstANodeThatClaimedFirst) {
  const Name early_high = MakeName(50, false);
  const Name late_low = MakeName(3, false);
  Node& a = Add(early_high, kContested, 0);
  RunUntil(400 * kNsPerMs);
  ASSERT_EQ(a.claimer.state(), State::kClaimed);
  Node& b = Add(late_low, kContested, now_);
  RunUntil(900 * kNsPerMs);
  EXPECT_EQ(b.claimer.state(), State::kClaimed);
  EXPECT_EQ(b.claimer.address(), kContested);
  EXPECT_EQ(a.claimer.state(), State::kCannotClaim);
  EXPECT_FALSE(a.claimer.CanSend(now_));
}

TEST_F(AddressClaimTest, BothSelfConfigurableTheHigherNameMoves) {
  const Name low = MakeName(1, true);
  const Name high = MakeName(2, true);
  Node& a = Add(high, 140, 0);
  Node& b = Add(low, 140, 0);
  RunUntil(800 * kNsPerMs);
  EXPECT_EQ(b.claimer.address(), 140);
  EXPECT_EQ(a.claimer.address(), 141);
  EXPECT_EQ(a.claimer.state(), State::kClaimed);
  EXPECT_EQ(b.claimer.state(), State::kClaimed);
}

TEST_F(AddressClaimTest, EveryNodeAnswersAGlobalRequestForAddressClaimed) {
  const Name n1 = MakeName(10, false);
  const Name n2 = MakeName(20, true);
  const Name n3 = MakeName(30, false);
  Node& a = Add(n1, kContested, 0);
  Node& b = Add(n2, kContested, 0);  // moves to 129
  Node& c = Add(n3, kContested, 0);  // cannot claim
  RunUntil(700 * kNsPerMs);
  ASSERT_EQ(a.claimer.state(), State::kClaimed);
  ASSERT_EQ(b.claimer.state(), State::kClaimed);
  ASSERT_EQ(c.claimer.state(), State::kCannotClaim);
  const std::size_t before_a = ClaimsOf(n1).size();
  const std::size_t before_b = ClaimsOf(n2).size();
  const std::size_t before_c = ClaimsOf(n3).size();

  // A tool with no address asks everybody.
  VirtualBusPort tool(bus_);
  const TimeNs asked = now_;
  ASSERT_TRUE(tool.Send(Encode(Request{kAddressClaimedPgn}, kNullAddress), asked));
  RunUntil(asked + 400 * kNsPerMs);

  const auto a_claims = ClaimsOf(n1);
  const auto b_claims = ClaimsOf(n2);
  const auto c_claims = ClaimsOf(n3);
  ASSERT_EQ(a_claims.size(), before_a + 1);
  ASSERT_EQ(b_claims.size(), before_b + 1);
  ASSERT_EQ(c_claims.size(), before_c + 1);
  EXPECT_EQ(SourceOf(a_claims.back().frame.id), kContested);
  EXPECT_EQ(SourceOf(b_claims.back().frame.id), b.claimer.address());
  EXPECT_EQ(SourceOf(c_claims.back().frame.id), kNullAddress);
  EXPECT_GE(c_claims.back().time, asked + CannotClaimDelayNs(n3));
  // Answering a request does not disturb anyone's state.
  EXPECT_EQ(a.claimer.state(), State::kClaimed);
  EXPECT_EQ(b.claimer.state(), State::kClaimed);
  Frame f;
  TimeNs t = 0;
  int answers = 0;
  while (tool.Receive(f, t)) answers += DecodeAddressClaimed(f) ? 1 : 0;
  EXPECT_EQ(answers, 3);
}

TEST_F(AddressClaimTest, ARequestToOneAddressIsAnsweredOnlyByThatNode) {
  const Name n1 = MakeName(10, false);
  const Name n2 = MakeName(20, false);
  Add(n1, 0x19, 0);
  Add(n2, 0x1C, 0);
  RunUntil(400 * kNsPerMs);
  VirtualBusPort tool(bus_);
  ASSERT_TRUE(tool.Send(Encode(Request{kAddressClaimedPgn}, 0x38, 0x1C), now_));
  // A request for another PGN is not ours to answer.
  ASSERT_TRUE(tool.Send(Encode(Request{65072}, 0x38), now_));
  RunUntil(now_ + 100 * kNsPerMs);
  EXPECT_EQ(ClaimsOf(n1).size(), 1u);
  EXPECT_EQ(ClaimsOf(n2).size(), 2u);
}

TEST_F(AddressClaimTest, AnIdleNodeIsSilent) {
  Node& a = Add(MakeName(1, false), 0x19);
  VirtualBusPort tool(bus_);
  ASSERT_TRUE(tool.Send(Encode(Request{kAddressClaimedPgn}, kNullAddress), 0));
  RunUntil(300 * kNsPerMs);
  EXPECT_EQ(a.claimer.state(), State::kIdle);
  EXPECT_TRUE(ClaimsOf(a.claimer.name()).empty());
}

/// A port whose transmit queue is full for the first `refuse` sends.
class RefusingPort : public CanPort {
 public:
  explicit RefusingPort(int refuse) : refuse_(refuse) {}
  bool Send(const Frame& frame, TimeNs now) override {
    if (refuse_ > 0) {
      --refuse_;
      return false;
    }
    sent.push_back({frame, now});
    return true;
  }
  bool Receive(Frame&, TimeNs&) override { return false; }
  std::vector<Delivered> sent;

 private:
  int refuse_;
};

TEST(AddressClaimer, RetriesARefusedClaimAndStartsTheWindowWhenItIsQueued) {
  RefusingPort port(2);
  AddressClaimer claimer(MakeName(1, false), 0x19, port);
  claimer.Start(0);
  EXPECT_FALSE(claimer.CanSend(kContentionTimeNs));
  claimer.Tick(1 * kNsPerMs);  // refused again
  claimer.Tick(2 * kNsPerMs);  // queued
  ASSERT_EQ(port.sent.size(), 1u);
  EXPECT_EQ(port.sent[0].time, 2 * kNsPerMs);
  EXPECT_EQ(claimer.Stats().send_refused, 2u);
  EXPECT_FALSE(claimer.CanSend(2 * kNsPerMs + kContentionTimeNs - 1));
  EXPECT_TRUE(claimer.CanSend(2 * kNsPerMs + kContentionTimeNs));
}

TEST(AddressClaimer, IgnoresMalformedAndForeignFrames) {
  RefusingPort port(0);
  AddressClaimer claimer(MakeName(1, false), 0x19, port);
  claimer.Start(0);
  Frame short_claim = Encode(AddressClaimed{MakeName(0, false)}, 0x19);
  short_claim.dlc = 7;  // a decoder reject: must not count as a contention
  claimer.OnFrame(short_claim, 1);
  Frame standard;
  standard.id = 0x600;
  standard.dlc = 3;
  claimer.OnFrame(standard, 2);
  EXPECT_EQ(claimer.state(), State::kClaiming);
  EXPECT_EQ(claimer.Stats().contentions_lost, 0u);
  EXPECT_EQ(port.sent.size(), 1u);
}

}  // namespace
}  // namespace ehsteer::can

namespace ehsteer::can {
namespace {

// NextDueNs / SendableFromNs: what a node serviced only on frames and deadlines relies on.
TEST(AddressClaimDeadlines, NameTheContentionEndAndNothingAfterIt) {
  VirtualBus bus(VirtualBusParams{});
  VirtualBusPort port(bus);
  VirtualBusPort other(bus);
  AddressClaimer c(MakeName(7, false), kContested, port);
  EXPECT_EQ(c.NextDueNs(), AddressClaimer::kNeverNs);  // idle: Tick does nothing
  EXPECT_EQ(c.SendableFromNs(), AddressClaimer::kNeverNs);
  const TimeNs t0 = 3 * kNsPerMs;
  c.Service(t0);  // starts the claim (the first call), drains, ticks
  EXPECT_EQ(c.state(), State::kClaiming);
  EXPECT_EQ(c.NextDueNs(), t0 + kContentionTimeNs);
  EXPECT_EQ(c.SendableFromNs(), t0 + kContentionTimeNs);
  EXPECT_FALSE(c.CanSend(t0 + kContentionTimeNs - 1));
  EXPECT_TRUE(c.CanSend(t0 + kContentionTimeNs));
  c.Tick(t0 + kContentionTimeNs);
  EXPECT_EQ(c.state(), State::kClaimed);
  EXPECT_EQ(c.NextDueNs(), AddressClaimer::kNeverNs);
  // A lower NAME takes the address: Cannot Claim is due after the NAME's delay.
  bus.AdvanceTo(t0 + kContentionTimeNs);
  const TimeNs t1 = t0 + kContentionTimeNs + kNsPerMs;
  other.Send(Encode(AddressClaimed{MakeName(1, false)}, kContested), t1);
  bus.AdvanceTo(t1 + kNsPerMs);
  c.Service(t1 + kNsPerMs);
  EXPECT_EQ(c.state(), State::kCannotClaim);
  EXPECT_EQ(bus.RxPending(0), 0u);  // Service drained the port
  EXPECT_EQ(c.SendableFromNs(), AddressClaimer::kNeverNs);
  const TimeNs due = c.NextDueNs();
  EXPECT_GE(due, t1);
  EXPECT_LE(due, t1 + kNsPerMs + 256 * kCannotClaimDelayStepNs);
}

TEST(AddressClaimDeadlines, ARefusedClaimIsDueAtOnce) {
  VirtualBusParams p;
  p.tx_queue_capacity = 1;
  VirtualBus bus(p);
  VirtualBusPort port(bus);
  VirtualBusPort listener(bus);
  ASSERT_TRUE(port.Send(Encode(AddressClaimed{MakeName(9, false)}, 0x20), 0));  // fills the FIFO
  AddressClaimer c(MakeName(7, false), kContested, port);
  c.Start(0);  // refused: the FIFO is full
  EXPECT_EQ(c.Stats().send_refused, 1u);
  EXPECT_EQ(c.NextDueNs(), 0);
  EXPECT_EQ(c.SendableFromNs(), AddressClaimer::kNeverNs);
}

}  // namespace
}  // namespace ehsteer::can
