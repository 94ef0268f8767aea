// The one thing a node needs from a CAN transport: send a frame, receive the next one.
// The in-process virtual bus, SocketCAN and the UDP bus each provide a CanPort, so the same
// node code runs inside the twin and on a tractor. Never throws; Send returns false when the
// frame could not be queued (counted by the caller).
#pragma once

#include "can/frame.h"
#include "can/virtual_bus.h"
#include "common/time.h"

namespace ehsteer::can {

class CanPort {
 public:
  virtual ~CanPort() = default;
  virtual bool Send(const Frame& frame, TimeNs now) = 0;
  virtual bool Receive(Frame& frame, TimeNs& timestamp) = 0;
};

/// A port on an in-process VirtualBus.
class VirtualBusPort final : public CanPort {
 public:
  explicit VirtualBusPort(VirtualBus& bus) : bus_(&bus), port_(bus.Attach()) {}
  bool Send(const Frame& frame, TimeNs now) override { return bus_->Send(port_, frame, now); }
  bool Receive(Frame& frame, TimeNs& timestamp) override {
    return bus_->Receive(port_, frame, timestamp);
  }
  /// Frames delivered to this port and not yet received.
  std::size_t RxPending() const { return bus_->RxPending(port_); }

 private:
  VirtualBus* bus_;
  int port_;
};

}  // namespace ehsteer::can
