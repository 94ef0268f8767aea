// ISO 11783-5 / J1939-81 address claiming for one node: pure, clock-free, never throws on the
// frame path.
//
// Ports:  input  - every frame the node receives (OnFrame) and the time (Start, Tick, OnFrame);
//         output - Address Claimed / Cannot Claim frames sent on the CanPort given at
//                  construction, and the state/address/CanSend queries.
// State machine (time t is passed in, never read from a clock):
//   kIdle        until Start(t).
//   kClaiming    Address Claimed (PGN 60928) sent from the current address at t_claim; the
//                contention window runs until t_claim + kContentionTimeNs (250 ms).
//   kClaimed     the window elapsed without losing the address (promoted by Tick/OnFrame).
//   kCannotClaim lost without a way out; the node answers requests for 60928 with Cannot Claim
//                (Address Claimed from kNullAddress) and sends nothing else.
// Contention: an Address Claimed for our address with another NAME. The numerically lower NAME
// (NameWins) keeps the address and re-sends its claim. The loser, if its NAME is
// self-configurable (bit 63), claims the first address of kSelfConfigurableFirst..Last after
// the one it lost (wrapping) that no other NAME has been seen claiming; otherwise, or when none
// is free, it goes to kCannotClaim and sends Cannot Claim after CannotClaimDelayNs(name)
// (0..153 ms = 0.6 ms x a byte derived from the NAME, J1939-81's pseudo-random delay).
// A Request (PGN 59904) for 60928 sent to the global address or to our address is answered
// with our claim (kClaiming/kClaimed) or with a delayed Cannot Claim (kCannotClaim). Before
// Start the node sends and answers nothing but already records the claims it hears.
// CanSend(t) is the gate for every other frame the node sends: true only in kClaiming/kClaimed
// with the claim actually queued and t >= t_claim + 250 ms.
// A frame the port refuses (Send false) is retried on the next Tick; refusals are counted.
// The table of claimed addresses (256 entries) lives in the object; nothing allocates.
// NextDueNs() is the earliest time Tick has anything to do (a refused frame to retry: at once;
// the end of the contention window; a delayed Cannot Claim): a node that is only serviced when
// a frame arrived or a deadline is due (sim::HilRig) asks it instead of ticking every period;
// between those times Tick changes nothing.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "can/can_port.h"
#include "can/frame.h"
#include "can/messages.h"
#include "common/time.h"

namespace ehsteer::can {

/// ISO 11783-5: a node may send only after 250 ms without a contending claim.
inline constexpr TimeNs kContentionTimeNs = 250 * kNsPerMs;
/// Self-configurable (dynamic) address range.
inline constexpr std::uint8_t kSelfConfigurableFirst = 128;
inline constexpr std::uint8_t kSelfConfigurableLast = 247;
/// Highest address a node may claim (254 = null, 255 = global).
inline constexpr std::uint8_t kMaxClaimableAddress = 253;
/// J1939-81: Cannot Claim is delayed by 0.6 ms x (0..255), i.e. 0..153 ms.
inline constexpr TimeNs kCannotClaimDelayStepNs = 600 * kNsPerUs;

/// Deterministic pseudo-random delay in [0, 153 ms] from the NAME (a 64-bit mix folded to one
/// byte), so two nodes that lose at the same instant rarely answer together.
TimeNs CannotClaimDelayNs(const Name& name);

struct AddressClaimStats {
  std::uint64_t claims_sent = 0;         ///< Address Claimed from a real address
  std::uint64_t cannot_claims_sent = 0;  ///< Address Claimed from kNullAddress
  std::uint64_t contentions_won = 0;
  std::uint64_t contentions_lost = 0;
  std::uint64_t requests_answered = 0;  ///< Requests for 60928 that we answered
  std::uint64_t send_refused = 0;       ///< port Send returned false (retried on Tick)
};

class AddressClaimer {
 public:
  enum class State : std::uint8_t { kIdle, kClaiming, kClaimed, kCannotClaim };

  /// Throws ConfigError for an invalid NAME (ValidateName) or a preferred address above 253.
  /// `port` is not owned and must outlive the claimer.
  AddressClaimer(const Name& name, std::uint8_t preferred_address, CanPort& port);

  /// Sends the first claim from the preferred address. A second Start restarts the procedure.
  void Start(TimeNs now);
  /// Feed every received frame; frames other than Address Claimed / Request are ignored.
  void OnFrame(const Frame& frame, TimeNs now);
  /// Sends what is due (delayed Cannot Claim, refused frames) and ends the contention window.
  void Tick(TimeNs now);

  /// For a node that listens to nothing but address claims: on the first call Start(now), then
  /// every frame waiting on the port to OnFrame, then Tick(now).
  void Service(TimeNs now);

  /// Earliest time Tick has something to do; kNeverNs when nothing is due (see the header).
  TimeNs NextDueNs() const;
  /// From when CanSend holds while nothing changes (the contention window's end); kNeverNs
  /// while it cannot (idle, lost, or the opening claim not yet queued).
  TimeNs SendableFromNs() const;
  static constexpr TimeNs kNeverNs = std::numeric_limits<TimeNs>::max();

  State state() const { return state_; }
  /// Current source address; kNullAddress in kIdle and kCannotClaim.
  std::uint8_t address() const;
  bool CanSend(TimeNs now) const;

  const Name& name() const { return name_; }
  const AddressClaimStats& Stats() const { return stats_; }
  /// True when a claim from another NAME for `address` has been seen (and not moved away).
  bool AddressTaken(std::uint8_t address) const { return taken_[address]; }

 private:
  void SendClaim(TimeNs now);
  void ScheduleCannotClaim(TimeNs now);
  void ServicePending(TimeNs now);
  void OnAddressClaimed(std::uint8_t source, const Name& other, TimeNs now);
  void OnRequest(std::uint8_t destination, TimeNs now);
  void LoseAddress(TimeNs now);
  /// Next free self-configurable address after `after` (wrapping); kNullAddress if none.
  std::uint8_t NextFreeAddress(std::uint8_t after) const;
  void Record(std::uint8_t address, std::uint64_t name);

  Name name_;
  std::uint64_t raw_name_ = 0;
  std::uint8_t preferred_ = 0;
  CanPort* port_;

  State state_ = State::kIdle;
  std::uint8_t address_ = kNullAddress;
  bool claim_pending_ = false;  ///< a claim must be (re-)sent
  bool claim_queued_ = false;   ///< the claim that opened the window went out
  TimeNs contention_end_ = 0;
  bool cannot_claim_pending_ = false;
  TimeNs cannot_claim_due_ = 0;

  std::array<bool, 256> taken_{};
  std::array<std::uint64_t, 256> owner_{};  ///< NAME seen claiming each address
  AddressClaimStats stats_;
};

}  // namespace ehsteer::can
