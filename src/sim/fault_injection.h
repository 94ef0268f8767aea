// Fault injection between the rig's nodes and their buses (`ehsteer faults`, docs/faults.md).
//
// A FaultyPort sits between one node and its CanPort and, from an onset time on, does one of:
//   kIsolate   the node is gone from the bus (process killed, cable cut): what it sends is
//              lost, it receives nothing; it does not know (Send still returns true)
//   kBusOff    the node's controller is bus-off: Send returns false, nothing is received
//   kRxDelay   every frame reaches the node delay_ns late (a congested gateway)
//   kTxEdit    frames the node sends are altered (see TxEdit); all others pass unchanged
// FaultInjector is the rig's PortInterposer: it wraps every node's port (inactive until armed)
// and keeps the time the ports compare their onset with. Nothing allocates after the rig is
// built; the delay line is a fixed ring (frames beyond it are dropped and counted).
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "can/can_port.h"
#include "can/fixed_queue.h"
#include "common/time.h"
#include "sim/hil_simulation.h"

namespace ehsteer::sim {

enum class PortFault { kNone, kIsolate, kBusOff, kRxDelay, kTxEdit };

enum class TxEdit {
  kNone,
  kFreezeWheelAngle,  ///< 0x105 keeps the value it had at the onset
  kNegateWheelAngle,  ///< 0x105 reports the angle with the wrong sign
  kTargetRaw,         ///< 0x600 bytes 2-3 replaced by `raw`
  kTargetMode,        ///< 0x600 byte 1 replaced by `raw`
  kLatitudeRaw,       ///< 129025 bytes 1-4 replaced by `raw` (1e-7 deg)
  kHeadingRaw,        ///< 127250 bytes 2-3 replaced by `raw` (1e-4 rad)
};

struct PortFaultSpec {
  PortFault fault = PortFault::kNone;
  TimeNs onset_ns = 0;
  TimeNs end_ns = -1;   ///< the fault stops here (-1: never)
  TimeNs delay_ns = 0;  ///< kRxDelay
  TxEdit edit = TxEdit::kNone;
  std::int64_t raw = 0;  ///< kTargetRaw / kTargetMode / kLatitudeRaw / kHeadingRaw
};

class FaultyPort final : public can::CanPort {
 public:
  static constexpr std::size_t kDelayCapacity = 1024;
  explicit FaultyPort(can::CanPort& inner) : inner_(&inner), delayed_(kDelayCapacity) {}
  void Arm(const PortFaultSpec& spec) { spec_ = spec; }
  void SetTime(TimeNs now) { now_ = now; }
  bool Send(const can::Frame& frame, TimeNs now) override;
  bool Receive(can::Frame& frame, TimeNs& timestamp) override;
  std::uint64_t dropped() const { return dropped_; }

 private:
  bool Active() const {
    return spec_.fault != PortFault::kNone && now_ >= spec_.onset_ns && (spec_.end_ns < 0 || now_ < spec_.end_ns);
  }
  void Edit(can::Frame& frame);

  can::CanPort* inner_;
  PortFaultSpec spec_;
  TimeNs now_ = 0;
  struct Held {
    can::Frame frame;
    TimeNs due = 0;
  };
  can::FixedQueue<Held> delayed_;
  bool have_frozen_ = false;
  std::array<std::uint8_t, 2> frozen_{};
  std::uint64_t dropped_ = 0;
};

class FaultInjector final : public PortInterposer {
 public:
  can::CanPort& Wrap(NodeRole role, can::CanPort& port) override;
  /// Arms the fault on the node's port; the node must exist in the rig.
  void Arm(NodeRole role, const PortFaultSpec& spec);
  void SetTime(TimeNs now);
  const FaultyPort* port(NodeRole role) const { return ports_[static_cast<std::size_t>(role)].get(); }

 private:
  std::array<std::unique_ptr<FaultyPort>, 8> ports_;
};

}  // namespace ehsteer::sim
