#include "can/virtual_bus.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "can/bit_timing.h"
#include "can/j1939.h"
#include "common/error.h"

namespace ehsteer::can {
namespace {

bool IsValidFrame(const Frame& f) {
  if (f.dlc > 8) return false;
  return f.extended ? f.id <= kExtendedIdMask : f.id <= kStandardIdMask;
}

// The fields FrameBitLength reads, compared without a library call (the data as one word).
bool SameBits(const Frame& a, const Frame& b) {
  std::uint64_t da = 0, db = 0;
  std::memcpy(&da, a.data.data(), sizeof da);
  std::memcpy(&db, b.data.data(), sizeof db);
  return a.id == b.id && a.extended == b.extended && a.dlc == b.dlc && da == db;
}

void RequirePositiveInt(const char* field, int value) {
  if (value <= 0) ThrowConfigError(field, std::to_string(value), "must be positive");
}

}  // namespace

VirtualBus::VirtualBus(const VirtualBusParams& params) : params_(params) {
  const int rate = params.bit_rate_bps;
  if (rate <= 0 || rate > 1'000'000 || kNsPerS % rate != 0) {
    ThrowConfigError("bit_rate_bps", std::to_string(rate),
                     "must be in (0, 1e6] and divide 1e9 (e.g. 250000 or 500000)");
  }
  RequirePositiveInt("max_ports", params.max_ports);
  RequirePositiveInt("tx_queue_capacity", params.tx_queue_capacity);
  RequirePositiveInt("rx_queue_capacity", params.rx_queue_capacity);
  bit_ns_ = kNsPerS / rate;
  // Reserving every port now means Attach() never moves existing ports.
  ports_.reserve(static_cast<std::size_t>(params.max_ports));
}

int VirtualBus::Attach() {
  if (static_cast<int>(ports_.size()) >= params_.max_ports) {
    ThrowConfigError("max_ports", std::to_string(params_.max_ports),
                     "all ports of the virtual bus are attached");
  }
  ports_.emplace_back(static_cast<std::size_t>(params_.tx_queue_capacity),
                      static_cast<std::size_t>(params_.rx_queue_capacity));
  return static_cast<int>(ports_.size()) - 1;
}

void VirtualBus::AddSink(FrameSink* sink) {
  EHSTEER_CHECK(sink != nullptr);
  if (sink_count_ >= kMaxSinks) {
    ThrowConfigError("sinks", std::to_string(sink_count_ + 1),
                     "more frame sinks than VirtualBus::kMaxSinks");
  }
  sinks_[static_cast<std::size_t>(sink_count_++)] = sink;
}

bool VirtualBus::Send(int port, const Frame& frame, TimeNs now) {
  CheckPort(port);
  Port& p = ports_[static_cast<std::size_t>(port)];
  if (!IsValidFrame(frame)) {
    ++stats_.invalid_frames;
    return false;
  }
  if (!p.tx.Push(TxEntry{frame, std::max(now, now_)})) {
    ++p.stats.tx_overflows;
    ++stats_.tx_overflows;
    return false;
  }
  ++tx_pending_;
  return true;
}

bool VirtualBus::StartNext(TimeNs now) {
  // One pass over the head-of-queue frames: the earliest queue time, the best (lowest key,
  // then lowest port) among those queued by free_at_, and the best among those queued at the
  // earliest time. The next frame starts at max(free_at_, earliest); if that is free_at_, every
  // frame queued by then contends, otherwise only those queued at `earliest`.
  bool any = false;
  TimeNs earliest = 0;
  int by_free = -1, at_earliest = -1;
  std::uint32_t key_free = 0, key_earliest = 0;
  const int count = static_cast<int>(ports_.size());
  for (int i = 0; i < count; ++i) {
    const Port& p = ports_[static_cast<std::size_t>(i)];
    if (p.tx.Empty()) continue;
    const TxEntry& e = p.tx.Front();
    const std::uint32_t key = ArbitrationKey(e.frame);
    if (e.queued_ns <= free_at_ && (by_free < 0 || key < key_free)) {
      by_free = i;
      key_free = key;
    }
    if (!any || e.queued_ns < earliest) {
      any = true;
      earliest = e.queued_ns;
      at_earliest = i;
      key_earliest = key;
    } else if (e.queued_ns == earliest && key < key_earliest) {
      at_earliest = i;
      key_earliest = key;
    }
  }
  if (!any) return false;
  const TimeNs start = std::max(free_at_, earliest);
  if (start > now) return false;
  const int winner = earliest <= free_at_ ? by_free : at_earliest;
  EHSTEER_CHECK(winner >= 0);
  Port& w = ports_[static_cast<std::size_t>(winner)];
  on_wire_frame_ = w.tx.Front().frame;
  w.tx.Drop();
  --tx_pending_;
  if (w.last_bits == 0 || !SameBits(on_wire_frame_, w.last_frame)) {
    w.last_frame = on_wire_frame_;
    w.last_bits = FrameBitLength(on_wire_frame_);
  }
  on_wire_ = true;
  on_wire_port_ = winner;
  on_wire_start_ = start;
  on_wire_end_ = start + static_cast<TimeNs>(w.last_bits) * bit_ns_;
  return true;
}

void VirtualBus::Deliver() {
  const TimeNs t = on_wire_end_;
  for (int i = 0; i < static_cast<int>(ports_.size()); ++i) {
    if (i == on_wire_port_) continue;
    Port& p = ports_[static_cast<std::size_t>(i)];
    if (p.rx.Push(RxEntry{on_wire_frame_, t})) {
      ++p.stats.frames_received;
    } else {
      ++p.stats.rx_overflows;
      ++stats_.rx_overflows;
    }
  }
  ++ports_[static_cast<std::size_t>(on_wire_port_)].stats.frames_sent;
  ++stats_.frames_delivered;
  stats_.busy_ns += on_wire_end_ - on_wire_start_;
  for (int s = 0; s < sink_count_; ++s) {
    sinks_[static_cast<std::size_t>(s)]->OnFrame(on_wire_frame_, t, params_.channel);
  }
  free_at_ = on_wire_end_;
  on_wire_ = false;
  on_wire_port_ = -1;
}

void VirtualBus::Run(TimeNs now) {
  while (true) {
    if (on_wire_) {
      if (on_wire_end_ > now) break;
      Deliver();
    }
    if (tx_pending_ == 0 || !StartNext(now)) break;
  }
}

bool VirtualBus::Idle() const { return !on_wire_ && tx_pending_ == 0; }

std::size_t VirtualBus::TxPending(int port) const {
  CheckPort(port);
  return ports_[static_cast<std::size_t>(port)].tx.Size();
}

TimeNs VirtualBus::BusyNs() const {
  return stats_.busy_ns + (on_wire_ ? now_ - on_wire_start_ : 0);
}

double VirtualBus::LoadPct(const BusLoadSnapshot& from, const BusLoadSnapshot& to) {
  const TimeNs window = to.time_ns - from.time_ns;
  if (window <= 0) return 0.0;
  return 100.0 * static_cast<double>(to.busy_ns - from.busy_ns) / static_cast<double>(window);
}

const PortStats& VirtualBus::StatsOf(int port) const {
  CheckPort(port);
  return ports_[static_cast<std::size_t>(port)].stats;
}

}  // namespace ehsteer::can
