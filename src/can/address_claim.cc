#include "can/address_claim.h"

#include <fmt/format.h>

#include "can/j1939.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

/// splitmix64's finalizer: every NAME bit moves the result, so NAMEs that differ only in the
/// identity number still get different delays.
std::uint64_t Mix(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 31;
  return x;
}

}  // namespace

TimeNs CannotClaimDelayNs(const Name& name) {
  const auto byte = static_cast<TimeNs>(Mix(EncodeName(name)) >> 56);
  return byte * kCannotClaimDelayStepNs;
}

AddressClaimer::AddressClaimer(const Name& name, std::uint8_t preferred_address, CanPort& port)
    : name_(name), preferred_(preferred_address), port_(&port) {
  ValidateName(name);
  if (preferred_address > kMaxClaimableAddress) {
    ThrowConfigError("preferred_address", fmt::format("{}", preferred_address),
                     "must be 0..253 (254 is the null address, 255 the global address)");
  }
  raw_name_ = EncodeName(name);
}

std::uint8_t AddressClaimer::address() const {
  return (state_ == State::kClaiming || state_ == State::kClaimed) ? address_ : kNullAddress;
}

bool AddressClaimer::CanSend(TimeNs now) const {
  return (state_ == State::kClaiming || state_ == State::kClaimed) && claim_queued_ &&
         now >= contention_end_;
}

void AddressClaimer::Start(TimeNs now) {
  state_ = State::kClaiming;
  address_ = preferred_;
  cannot_claim_pending_ = false;
  claim_queued_ = false;
  claim_pending_ = true;
  SendClaim(now);
}

void AddressClaimer::SendClaim(TimeNs now) {
  if (port_->Send(Encode(AddressClaimed{name_}, address_), now)) {
    ++stats_.claims_sent;
    claim_pending_ = false;
    if (!claim_queued_) {
      claim_queued_ = true;
      contention_end_ = now + kContentionTimeNs;
    }
  } else {
    ++stats_.send_refused;
    claim_pending_ = true;
  }
}

void AddressClaimer::ScheduleCannotClaim(TimeNs now) {
  if (cannot_claim_pending_) return;
  cannot_claim_pending_ = true;
  cannot_claim_due_ = now + CannotClaimDelayNs(name_);
}

void AddressClaimer::ServicePending(TimeNs now) {
  if (state_ == State::kCannotClaim) {
    if (cannot_claim_pending_ && now >= cannot_claim_due_) {
      if (port_->Send(Encode(AddressClaimed{name_}, kNullAddress), now)) {
        ++stats_.cannot_claims_sent;
        cannot_claim_pending_ = false;
      } else {
        ++stats_.send_refused;
      }
    }
    return;
  }
  if (state_ == State::kIdle) return;
  if (claim_pending_) SendClaim(now);
  if (state_ == State::kClaiming && claim_queued_ && now >= contention_end_) {
    state_ = State::kClaimed;
  }
}

void AddressClaimer::Tick(TimeNs now) { ServicePending(now); }

void AddressClaimer::Service(TimeNs now) {
  if (state_ == State::kIdle) Start(now);  // Start leaves kIdle for good
  Frame f;
  TimeNs ts = 0;
  while (port_->Receive(f, ts)) OnFrame(f, ts);
  Tick(now);
}

TimeNs AddressClaimer::NextDueNs() const {
  switch (state_) {
    case State::kIdle:
      return kNeverNs;
    case State::kCannotClaim:
      return cannot_claim_pending_ ? cannot_claim_due_ : kNeverNs;
    case State::kClaiming:
    case State::kClaimed:
      break;
  }
  if (claim_pending_) return 0;  // retried on the next Tick
  if (state_ == State::kClaiming && claim_queued_) return contention_end_;
  return kNeverNs;
}

TimeNs AddressClaimer::SendableFromNs() const {
  const bool holds = state_ == State::kClaiming || state_ == State::kClaimed;
  return holds && claim_queued_ ? contention_end_ : kNeverNs;
}

void AddressClaimer::OnFrame(const Frame& frame, TimeNs now) {
  if (frame.extended) {
    const std::uint32_t pgn = PgnOf(frame.id);
    if (pgn == kAddressClaimedPgn) {
      if (const auto claim = DecodeAddressClaimed(frame)) {
        OnAddressClaimed(SourceOf(frame.id), claim.value.name, now);
      }
    } else if (pgn == kRequestPgn && state_ != State::kIdle) {
      if (const auto request = DecodeRequest(frame);
          request && request.value.requested_pgn == kAddressClaimedPgn) {
        OnRequest(DestinationOf(frame.id), now);
      }
    }
  }
  ServicePending(now);
}

void AddressClaimer::OnAddressClaimed(std::uint8_t source, const Name& other, TimeNs now) {
  const std::uint64_t raw_other = EncodeName(other);
  // Our own NAME: an echo of our frame, or a twin with the same NAME we cannot tell apart.
  if (raw_other == raw_name_) return;
  if (source == kNullAddress || source == kGlobalAddress) {
    Record(kNullAddress, raw_other);  // it holds no address any more
    return;
  }
  const bool ours = (state_ == State::kClaiming || state_ == State::kClaimed) && source == address_;
  if (!ours) {
    Record(source, raw_other);
    return;
  }
  if (raw_name_ < raw_other) {
    ++stats_.contentions_won;
    SendClaim(now);  // re-assert; the window of the first claim keeps running
    return;
  }
  ++stats_.contentions_lost;
  Record(source, raw_other);
  LoseAddress(now);
}

void AddressClaimer::LoseAddress(TimeNs now) {
  const std::uint8_t next =
      name_.self_configurable_address ? NextFreeAddress(address_) : kNullAddress;
  if (next == kNullAddress) {
    state_ = State::kCannotClaim;
    address_ = kNullAddress;
    claim_pending_ = false;
    claim_queued_ = false;
    ScheduleCannotClaim(now);
    return;
  }
  state_ = State::kClaiming;
  address_ = next;
  claim_queued_ = false;
  SendClaim(now);
}

void AddressClaimer::OnRequest(std::uint8_t destination, TimeNs now) {
  if (state_ == State::kCannotClaim) {
    if (destination == kGlobalAddress) {
      ++stats_.requests_answered;
      ScheduleCannotClaim(now);
    }
    return;
  }
  if (destination != kGlobalAddress && destination != address_) return;
  ++stats_.requests_answered;
  SendClaim(now);
}

std::uint8_t AddressClaimer::NextFreeAddress(std::uint8_t after) const {
  constexpr int kFirst = kSelfConfigurableFirst;
  constexpr int kCount = kSelfConfigurableLast - kSelfConfigurableFirst + 1;
  // Start just after the lost address when it is inside the range, else at the range start.
  const int start = (after >= kFirst && after <= kSelfConfigurableLast) ? after - kFirst + 1 : 0;
  for (int i = 0; i < kCount; ++i) {
    const int candidate = kFirst + (start + i) % kCount;
    if (candidate != after && !taken_[static_cast<std::size_t>(candidate)]) {
      return static_cast<std::uint8_t>(candidate);
    }
  }
  return kNullAddress;
}

void AddressClaimer::Record(std::uint8_t address, std::uint64_t name) {
  for (std::size_t a = 0; a < taken_.size(); ++a) {
    if (taken_[a] && owner_[a] == name) taken_[a] = false;
  }
  if (address == kNullAddress || address == kGlobalAddress) return;
  taken_[address] = true;
  owner_[address] = name;
}

}  // namespace ehsteer::can
