#include "sim/fault_injection.h"

#include "can/j1939.h"
#include "can/messages.h"
#include "common/error.h"

namespace ehsteer::sim {

namespace {
void PutLe(can::Frame& f, int index, int bytes, std::int64_t raw) {
  const auto v = static_cast<std::uint64_t>(raw);
  for (int i = 0; i < bytes; ++i) f.data[index + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
}  // namespace

void FaultyPort::Edit(can::Frame& f) {
  switch (spec_.edit) {
    case TxEdit::kNone: break;
    case TxEdit::kFreezeWheelAngle:
    case TxEdit::kNegateWheelAngle: {
      if (f.extended || f.id != can::kSteeredWheelAngleId) break;
      if (spec_.edit == TxEdit::kFreezeWheelAngle) {
        if (!have_frozen_) {
          have_frozen_ = true;
          frozen_ = {f.data[0], f.data[1]};
        }
        f.data[0] = frozen_[0];
        f.data[1] = frozen_[1];
        break;
      }
      const auto d = can::DecodeSteeredWheelAngle(f);
      if (d && d.value.wheel_angle_deg) {
        f = can::Encode(can::SteeredWheelAngle{0.0 - *d.value.wheel_angle_deg});
      }
      break;
    }
    case TxEdit::kTargetRaw:
      if (!f.extended && f.id == can::kTargetAngleId) PutLe(f, 1, 2, spec_.raw);
      break;
    case TxEdit::kTargetMode:
      if (!f.extended && f.id == can::kTargetAngleId) f.data[0] = static_cast<std::uint8_t>(spec_.raw);
      break;
    case TxEdit::kLatitudeRaw:
      if (f.extended && can::PgnOf(f.id) == can::kGnssPositionPgn) PutLe(f, 0, 4, spec_.raw);
      break;
    case TxEdit::kHeadingRaw:
      if (f.extended && can::PgnOf(f.id) == can::kVesselHeadingPgn) PutLe(f, 1, 2, spec_.raw);
      break;
  }
}

bool FaultyPort::Send(const can::Frame& frame, TimeNs now) {
  if (!Active()) return inner_->Send(frame, now);
  switch (spec_.fault) {
    case PortFault::kIsolate: ++dropped_; return true;
    case PortFault::kBusOff: ++dropped_; return false;
    case PortFault::kTxEdit: {
      can::Frame edited = frame;
      Edit(edited);
      return inner_->Send(edited, now);
    }
    default: return inner_->Send(frame, now);
  }
}

bool FaultyPort::Receive(can::Frame& frame, TimeNs& timestamp) {
  if (!Active() || spec_.fault == PortFault::kTxEdit) return inner_->Receive(frame, timestamp);
  if (spec_.fault == PortFault::kRxDelay) {
    can::Frame f;
    TimeNs ts = 0;
    while (inner_->Receive(f, ts)) {
      if (!delayed_.Push({f, ts + spec_.delay_ns})) ++dropped_;
    }
    if (delayed_.Empty() || delayed_.Front().due > now_) return false;
    Held h;
    delayed_.Pop(h);
    frame = h.frame;
    timestamp = h.due;  // it arrives late, and looks fresh
    return true;
  }
  while (inner_->Receive(frame, timestamp)) ++dropped_;  // isolated or bus-off: hears nothing
  return false;
}

can::CanPort& FaultInjector::Wrap(NodeRole role, can::CanPort& port) {
  auto& slot = ports_[static_cast<std::size_t>(role)];
  slot = std::make_unique<FaultyPort>(port);
  return *slot;
}

void FaultInjector::Arm(NodeRole role, const PortFaultSpec& spec) {
  auto& slot = ports_[static_cast<std::size_t>(role)];
  EHSTEER_CHECK(slot != nullptr);
  slot->Arm(spec);
}

void FaultInjector::SetTime(TimeNs now) {
  for (auto& p : ports_) {
    if (p) p->SetTime(now);
  }
}

}  // namespace ehsteer::sim
