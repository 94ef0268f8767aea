// In-process virtual CAN channel with bit-exact timing, the default transport of simulations
// and tests.
//
// Nodes Attach() and get a port. Send(port, frame, now) puts the frame in the port's transmit
// FIFO; AdvanceTo(now) runs the bus up to `now`:
//   - Whenever the bus is idle at time t and some port's oldest pending frame was queued at or
//     before t, arbitration takes, among those head-of-queue frames, the one with the lowest
//     ArbitrationKey (can/bit_timing.h; equal keys: lowest port, a collision the model ignores).
//   - The winner occupies the bus for FrameBitLength(frame) bit times (real CRC-15 and stuffing,
//     including the 3-bit intermission) and is delivered at t_end = t + bits * bit_time to the
//     receive FIFO of every OTHER attached port, and to every FrameSink, with timestamp t_end.
//     Counting the intermission makes the delivery 3 bit times later than a real controller's
//     EOF interrupt; it keeps "delivered" equal to "bus free again".
//   - No errors, error frames or retransmissions are modelled; the transmit FIFO is strict
//     (a port's second frame waits for its first, as with a SocketCAN queue).
// Time only moves forward: AdvanceTo(t) with t before Now() does nothing, and a frame sent with
// a time before Now() is treated as sent at Now().
// Capacities are fixed in VirtualBusParams: after construction and Attach() nothing allocates.
// Per-frame bookkeeping is kept small for the simulation's hot loop: AdvanceTo returns at once
// when no frame is on the wire or queued, and each port remembers its last frame and that
// frame's length, so a frame repeated bit for bit is not measured again (the same length).
// A full transmit FIFO rejects the frame (Send returns false); a full receive FIFO drops the
// newly delivered frame, like a controller overrun. Both are counted.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "can/fixed_queue.h"
#include "can/frame.h"
#include "can/frame_sink.h"
#include "common/error.h"
#include "common/time.h"

namespace ehsteer::can {

struct VirtualBusParams {
  int bit_rate_bps = 250'000;  ///< must divide 1e9 so a bit is a whole number of ns
  int channel = 1;             ///< reported to FrameSinks (project channels: 1 and 2)
  int max_ports = 16;
  int tx_queue_capacity = 32;   ///< frames per port
  int rx_queue_capacity = 256;  ///< frames per port
};

struct BusStats {
  std::uint64_t frames_delivered = 0;  ///< frames that completed transmission
  std::uint64_t tx_overflows = 0;      ///< Send() refused: transmit FIFO full
  std::uint64_t rx_overflows = 0;      ///< deliveries dropped: a receive FIFO full
  std::uint64_t invalid_frames = 0;    ///< Send() refused: DLC > 8 or id too wide
  TimeNs busy_ns = 0;                  ///< bus time of completed frames
};

struct PortStats {
  std::uint64_t frames_sent = 0;      ///< transmitted by this port
  std::uint64_t frames_received = 0;  ///< put in this port's receive FIFO
  std::uint64_t tx_overflows = 0;
  std::uint64_t rx_overflows = 0;
};

/// Busy time up to a moment; two of them give the load over the window between.
struct BusLoadSnapshot {
  TimeNs time_ns = 0;
  TimeNs busy_ns = 0;
};

class VirtualBus {
 public:
  static constexpr int kMaxSinks = 4;

  /// Throws ConfigError for a bit rate that is not positive, above 1 Mbit/s or does not divide
  /// 1e9, and for non-positive capacities.
  explicit VirtualBus(const VirtualBusParams& params);
  // Nodes hold port numbers into this object; a copy would silently fork the bus.
  VirtualBus(const VirtualBus&) = delete;
  VirtualBus& operator=(const VirtualBus&) = delete;

  /// New port; throws ConfigError when max_ports are attached.
  int Attach();
  /// Registers an observer (not owned, must outlive the bus); ConfigError beyond kMaxSinks.
  void AddSink(FrameSink* sink);

  bool Send(int port, const Frame& frame, TimeNs now);
  void AdvanceTo(TimeNs now) {
    if (now < now_) return;
    if (on_wire_ || tx_pending_ > 0) Run(now);
    now_ = now;
  }
  /// Oldest frame delivered to `port`, with its delivery time; false when none.
  bool Receive(int port, Frame& frame, TimeNs& timestamp) {
    CheckPort(port);
    Port& p = ports_[static_cast<std::size_t>(port)];
    if (p.rx.Empty()) return false;
    const RxEntry& entry = p.rx.Front();
    frame = entry.frame;
    timestamp = entry.delivered_ns;
    p.rx.Drop();
    return true;
  }

  TimeNs Now() const { return now_; }
  TimeNs BitTimeNs() const { return bit_ns_; }
  int BitRateBps() const { return params_.bit_rate_bps; }
  int Channel() const { return params_.channel; }
  int PortCount() const { return static_cast<int>(ports_.size()); }
  /// True when no frame is on the wire and no port has one queued.
  bool Idle() const;
  std::size_t TxPending(int port) const;
  std::size_t RxPending(int port) const {
    CheckPort(port);
    return ports_[static_cast<std::size_t>(port)].rx.Size();
  }

  /// Bus-busy time up to Now(), including the elapsed part of a frame still on the wire.
  TimeNs BusyNs() const;
  BusLoadSnapshot Snapshot() const { return {now_, BusyNs()}; }
  /// 100 * busy / elapsed between two snapshots; 0 for an empty window.
  static double LoadPct(const BusLoadSnapshot& from, const BusLoadSnapshot& to);

  const BusStats& Stats() const { return stats_; }
  const PortStats& StatsOf(int port) const;

 private:
  struct TxEntry {
    Frame frame;
    TimeNs queued_ns = 0;
  };
  struct RxEntry {
    Frame frame;
    TimeNs delivered_ns = 0;
  };
  struct Port {
    Port(std::size_t tx_capacity, std::size_t rx_capacity) : tx(tx_capacity), rx(rx_capacity) {}
    FixedQueue<TxEntry> tx;
    FixedQueue<RxEntry> rx;
    PortStats stats;
    Frame last_frame;   ///< the last frame this port put on the wire
    int last_bits = 0;  ///< its FrameBitLength; 0 before the first
  };

  void CheckPort(int port) const {
    EHSTEER_CHECK(port >= 0 && port < static_cast<int>(ports_.size()));
  }
  /// AdvanceTo's work when a frame is on the wire or queued.
  void Run(TimeNs now);
  /// Starts the next frame if one may start at or before `now`; false if none.
  bool StartNext(TimeNs now);
  void Deliver();

  VirtualBusParams params_;
  TimeNs bit_ns_ = 0;
  std::vector<Port> ports_;
  std::array<FrameSink*, kMaxSinks> sinks_{};
  int sink_count_ = 0;

  TimeNs now_ = 0;
  TimeNs free_at_ = 0;  ///< end of the last frame (bus idle from then on)
  bool on_wire_ = false;
  int on_wire_port_ = -1;
  Frame on_wire_frame_;
  TimeNs on_wire_start_ = 0;
  TimeNs on_wire_end_ = 0;
  std::size_t tx_pending_ = 0;  ///< frames in all transmit FIFOs
  BusStats stats_;
};

}  // namespace ehsteer::can
