#include "ecu/realtime_loop.h"

#include <cerrno>
#include <cstring>
#include <ctime>

#include <fmt/format.h>
#include <sched.h>

#include "common/error.h"

namespace ehsteer::ecu {

TimeNs MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void LatenessHistogram::Add(TimeNs lateness_ns) {
  if (lateness_ns < 0) lateness_ns = 0;
  const TimeNs us = lateness_ns / kNsPerUs;
  std::size_t i = 0;
  while (i + 1 < kBoundsUs.size() && us >= kBoundsUs[i]) ++i;
  ++counts[i];
  ++total;
  if (lateness_ns > max_ns) max_ns = lateness_ns;
}

std::uint64_t LatenessHistogram::Over(TimeNs limit_ns) const {
  // Exact only at bucket bounds; callers use the 1 ms bound.
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kBoundsUs.size(); ++i) {
    const TimeNs lower = i == 0 ? 0 : static_cast<TimeNs>(kBoundsUs[i - 1]) * kNsPerUs;
    if (lower >= limit_ns) n += counts[i];
  }
  return n;
}

std::string LatenessHistogram::ToString() const {
  std::string s = fmt::format("{} periods, max {:.0f} us late:", total, ToSeconds(max_ns) * 1e6);
  for (std::size_t i = 0; i < kBoundsUs.size(); ++i) {
    const int lo = i == 0 ? 0 : kBoundsUs[i - 1];
    if (i + 1 == kBoundsUs.size()) {
      s += fmt::format(" >{}us:{}", lo, counts[i]);
    } else {
      s += fmt::format(" {}-{}us:{}", lo, kBoundsUs[i], counts[i]);
    }
  }
  return s;
}

RealTimeLoop::RealTimeLoop(TimeNs period_ns) : period_(period_ns), start_(MonotonicNs()) {
  RequireInRange("period_s", ToSeconds(period_ns), 1e-5, 10.0);
}

bool RealTimeLoop::EnableSchedFifo(int priority, std::string* why) {
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    if (why) *why = fmt::format("sched_setscheduler(SCHED_FIFO, {}): {}", priority, std::strerror(errno));
    return false;
  }
  return true;
}

TimeNs RealTimeLoop::WaitNext() {
  ++k_;
  const TimeNs deadline = start_ + static_cast<TimeNs>(k_) * period_;
  timespec ts{};
  ts.tv_sec = deadline / kNsPerS;
  ts.tv_nsec = deadline % kNsPerS;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  lateness_.Add(MonotonicNs() - deadline);
  return deadline;
}

ProcessLoop::ProcessLoop(TimeNs period_ns, TimeNs duration_ns, const std::atomic<bool>& stop, bool tick_at_start)
    : clock_(period_ns), period_(period_ns), duration_(duration_ns), stop_(&stop), first_now_(tick_at_start) {}

bool ProcessLoop::Next(TimeNs& t) {
  if (first_now_) {
    first_now_ = false;
    t = 0;
  } else {
    t = clock_.WaitNext() - clock_.start_ns();
  }
  return !stop_->load() && (duration_ <= 0 || t < duration_);
}

bool ProcessLoop::LogDue(TimeNs t) {
  if (t < next_log_) return false;
  next_log_ += 10 * kNsPerMs;
  return true;
}

bool ProcessLoop::StatusDue(TimeNs t) {
  if (t < next_status_) return false;
  next_status_ += kNsPerS;
  return true;
}

std::string ProcessLoop::ScheduleReport() const {
  return "schedule: " + lateness().ToString() + "\n" +
         fmt::format("periods more than {} ms late: {}\n", period_ / kNsPerMs, lateness().Over(period_));
}

}  // namespace ehsteer::ecu
