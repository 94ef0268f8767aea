// A periodic real-time loop on CLOCK_MONOTONIC for the ECU and plant processes.
//
// Deadlines are absolute, start + k * period, and each wait is clock_nanosleep(TIMER_ABSTIME),
// so the schedule never drifts however long a run lasts (a late period does not push the next
// ones). Optional SCHED_FIFO (needs CAP_SYS_NICE; refusal is reported, not fatal). Every wake-up's
// lateness behind its deadline goes into a fixed histogram; nothing allocates after construction.
// ProcessLoop is the loop the three processes (ehsteer ecu, plant, tracker) share: time since
// the start in whole periods, t = k * period, until the stop flag (the signal handlers') is set
// or t reaches the duration, with the 10 ms log and 1 s status cadences:
//   log due at t >= next_log (next_log = 0, 10 ms, 20 ms, ...),
//   status due at t >= next_status (next_status = 1 s, 2 s, ...).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "common/time.h"

namespace ehsteer::ecu {

TimeNs MonotonicNs();

struct LatenessHistogram {
  /// Upper bounds of the buckets [us]; the last bucket takes everything above the previous one.
  static constexpr std::array<int, 7> kBoundsUs = {50, 100, 200, 500, 1000, 5000, 1 << 30};
  std::array<std::uint64_t, 7> counts{};
  TimeNs max_ns = 0;
  std::uint64_t total = 0;
  void Add(TimeNs lateness_ns);
  /// Periods whose wake-up was more than `limit_ns` late.
  std::uint64_t Over(TimeNs limit_ns) const;
  std::string ToString() const;
};

class RealTimeLoop {
 public:
  explicit RealTimeLoop(TimeNs period_ns);
  /// Tries SCHED_FIFO at `priority`; returns false and sets *why when refused.
  static bool EnableSchedFifo(int priority, std::string* why);
  /// Sleeps until the next deadline and returns it (absolute monotonic ns).
  TimeNs WaitNext();
  TimeNs start_ns() const { return start_; }
  std::uint64_t periods() const { return k_; }
  const LatenessHistogram& lateness() const { return lateness_; }

 private:
  TimeNs period_;
  TimeNs start_;
  std::uint64_t k_ = 0;
  LatenessHistogram lateness_;
};

class ProcessLoop {
 public:
  /// duration_ns 0: no end. tick_at_start: the first Next returns t = 0 at once (a plant that
  /// must step from its initial state); otherwise it waits for the first period (t = period).
  ProcessLoop(TimeNs period_ns, TimeNs duration_ns, const std::atomic<bool>& stop, bool tick_at_start);
  /// Waits for the next period and sets t (time since the start); false once `stop` is set or
  /// t >= the duration (t is still set: how far the run got).
  bool Next(TimeNs& t);
  /// The 10 ms log cadence (above); true at most once a period.
  bool LogDue(TimeNs t);
  /// The 1 s status cadence (above).
  bool StatusDue(TimeNs t);
  /// The processes' closing lines: "schedule: <histogram>" and the count of periods more than
  /// one period late.
  std::string ScheduleReport() const;
  const RealTimeLoop& clock() const { return clock_; }
  const LatenessHistogram& lateness() const { return clock_.lateness(); }

 private:
  RealTimeLoop clock_;
  TimeNs period_;
  TimeNs duration_;
  const std::atomic<bool>* stop_;
  bool first_now_;
  TimeNs next_log_ = 0;
  TimeNs next_status_ = kNsPerS;
};

}  // namespace ehsteer::ecu
