// Puts the frames of several bus channels back into one time order for a merged log.
//
// Each VirtualBus hands its frames to the sinks when it is advanced, so with two channels
// advanced one after the other a log received channel 1's frames up to t before channel 2's
// frames up to t: the merged file stepped back by up to a step (0.6 ms seen). The buffer holds
// every frame for window_ns of bus time and releases the frames older than the newest one
// minus the window, oldest first (ties in arrival order), so the output never steps back as
// long as no frame arrives more than window_ns after a later-stamped one. One that does (none
// in the simulation, where the skew is one step) is released at once with the time of the last
// frame released - order is kept, its timestamp is moved - and counted in moved().
//
// Used on the frame path: Push allocates only when the buffer outgrows what it had reserved.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "can/frame.h"
#include "common/time.h"

namespace ehsteer::can {

/// Holding time of the loggers: far above the skew between channels (one simulation step).
inline constexpr TimeNs kLogReorderWindowNs = 20 * kNsPerMs;

class TimeOrderBuffer {
 public:
  struct Entry {
    TimeNs timestamp = 0;
    int channel = 0;
    Frame frame;
    std::uint64_t sequence = 0;  ///< arrival order, breaks timestamp ties
  };

  explicit TimeOrderBuffer(TimeNs window_ns = kLogReorderWindowNs) : window_ns_(window_ns) {
    heap_.reserve(1024);
  }

  /// Adds a frame and passes every frame now due to emit(const Entry&), oldest first.
  template <typename Emit>
  void Push(const Frame& frame, TimeNs timestamp, int channel, Emit&& emit) {
    if (released_any_ && timestamp < last_released_) {
      ++moved_;
      emit(Entry{last_released_, channel, frame, sequence_++});
      return;
    }
    heap_.push_back(Entry{timestamp, channel, frame, sequence_++});
    std::push_heap(heap_.begin(), heap_.end(), Later);
    newest_ = std::max(newest_, timestamp);
    while (!heap_.empty() && heap_.front().timestamp <= newest_ - window_ns_) Release(emit);
  }

  /// Passes every held frame to emit, oldest first (at the end of a run).
  template <typename Emit>
  void Drain(Emit&& emit) {
    while (!heap_.empty()) Release(emit);
  }

  /// Frames that came too late to be put in order (their timestamps were moved).
  std::uint64_t moved() const { return moved_; }

 private:
  static bool Later(const Entry& a, const Entry& b) {
    return a.timestamp != b.timestamp ? a.timestamp > b.timestamp : a.sequence > b.sequence;
  }
  template <typename Emit>
  void Release(Emit& emit) {
    std::pop_heap(heap_.begin(), heap_.end(), Later);
    const Entry e = heap_.back();
    heap_.pop_back();
    last_released_ = e.timestamp;
    released_any_ = true;
    emit(e);
  }

  TimeNs window_ns_;
  std::vector<Entry> heap_;
  TimeNs newest_ = 0;
  TimeNs last_released_ = 0;
  bool released_any_ = false;
  std::uint64_t sequence_ = 0;
  std::uint64_t moved_ = 0;
};

}  // namespace ehsteer::can
