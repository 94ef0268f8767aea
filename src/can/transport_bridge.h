// Joins an in-process VirtualBus to a real transport (UDP bus, SocketCAN): frames delivered on
// the local bus go out on the transport, frames from the transport are sent on the local bus.
// Lets a process host several nodes (the twin's PVED-CC, sensor, EPS, target source) that see
// each other through the local bus and the rest of the network through the transport.
#pragma once

#include <cstdint>

#include "can/can_port.h"
#include "can/virtual_bus.h"

namespace ehsteer::can {

class TransportBridge {
 public:
  TransportBridge(VirtualBus& local, CanPort& transport)
      : local_(local), transport_(&transport) {}
  /// Moves every pending frame both ways; `now` is the local bus's time.
  void Pump(TimeNs now) {
    Frame f;
    TimeNs ts = 0;
    while (transport_->Receive(f, ts)) {
      if (local_.Send(f, now)) {
        ++in_;
      } else {
        ++dropped_;
      }
    }
    while (local_.Receive(f, ts)) {
      if (transport_->Send(f, now)) {
        ++out_;
      } else {
        ++dropped_;
      }
    }
  }
  std::uint64_t frames_in() const { return in_; }
  std::uint64_t frames_out() const { return out_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  VirtualBusPort local_;
  CanPort* transport_;
  std::uint64_t in_ = 0, out_ = 0, dropped_ = 0;
};

}  // namespace ehsteer::can
