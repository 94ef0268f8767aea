#include "experiments/calibrate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <span>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "can/j1939.h"
#include "can/messages.h"
#include "can/virtual_bus.h"
#include "common/error.h"
#include "experiments/metrics.h"
#include "experiments/plot.h"
#include "experiments/runner.h"
#include "sim/hil_simulation.h"

namespace ehsteer::experiments {

namespace {
constexpr TimeNs kControlPeriodNs = 10 * kNsPerMs;  // the ECU's valve command period
constexpr double kMaxSensorDeg = 45.0;               // the ECU's plausible range (steering_ecu.h)
constexpr double kDeadBandFirst = 20.0;
constexpr double kDeadBandStep = 4.0;
constexpr double kDeadBandGiveUp = 120.0;
constexpr double kImpulseResolution = 5.0;
constexpr double kPairSpread = 0.10;  // left and right rates of a set-point: repeat beyond this
constexpr int kMaxRepeats = 2;
constexpr double kPositionMaxS = 15.0;
constexpr double kPositionHoldS = 0.3;
constexpr double kPositionGainPerDeg = 6.0;  // set-point units per degree of error above db
constexpr double kPositionMaxSetpoint = 120.0;
constexpr double kCoastS = 0.3;               // motion after a block that is still the valve's
constexpr double kMaxCoastS = 2.0;            // ... at most this long (a loaded cylinder creeps)
constexpr double kRestDegPerTick = 0.02;      // at rest: under 2 deg/s over one 10 ms control step
constexpr double kRecentreDeg = 3.0;          // probes start within this of the centre
// Dead time: the rule of `identify deadtime`, sine-lag (identify.cc).
constexpr double kSineAmplitudeDeg = 5.0;
constexpr double kSineFrequencyHz = 0.25;
constexpr double kSineRunInS = 2.0;
constexpr int kSinePeriods = 3;
constexpr double kSineMaxLagS = 1.5;

std::string Deg(double v) { return fmt::format("{:+.2f} deg", v); }
const char* DirName(int sign) { return sign > 0 ? "left (+)" : "right (-)"; }
/// The direction of search index k (0: extend, +1; 1: retract, -1).
int SearchSign(int k) { return k == 0 ? 1 : -1; }
}  // namespace

const char* ToString(CalibratorState s) {
  switch (s) {
    case CalibratorState::kClaiming: return "claiming";
    case CalibratorState::kReady: return "ready";
    case CalibratorState::kRunning: return "running";
    case CalibratorState::kDone: return "done";
    case CalibratorState::kAborted: return "aborted";
  }
  return "?";
}

void CalibrationOptions::Validate() const {
  RequireInRange("--centre", centre_deg, -30.0, 30.0);
  RequireInRange("--limit", limit_deg, 8.0, 40.0);
  if (std::fabs(centre_deg) + limit_deg > kMaxSensorDeg) {
    ThrowConfigError("--limit", fmt::format("{}", limit_deg),
                     fmt::format("centre {} + limit must stay within the sensor's +-{} deg", centre_deg, kMaxSensorDeg));
  }
  RequireInRange("--start", start_deg, 2.0, limit_deg - 1.0);
  RequireInRange("--window", window_deg, 0.5, start_deg - 1.0);
  for (const double sp : setpoints) RequireInRange("--setpoints", sp, 1.0, 250.0);
  if (!setpoints.empty() && setpoints.size() < 3) {
    ThrowConfigError("--setpoints", fmt::format("{} values", setpoints.size()), "give at least 3 for a fit");
  }
  RequireInRange("motion_threshold_deg", motion_threshold_deg, 0.02, 2.0);
  RequireInRange("probe_hold_s", probe_hold_s, 0.1, 10.0);
  RequireInRange("pulse_watch_s", pulse_watch_s, 0.1, 5.0);
  RequireInRange("settle_s", settle_s, kCoastS + 0.05, 10.0);
  RequireInRange("--wheel-timeout", wheel_timeout_s, 0.02, 2.0);
  RequireInRange("--manual-input", manual_input_deg, 0.1, 10.0);
  RequireInRange("position_tolerance_deg", position_tolerance_deg, 0.05, 3.0);
  RequireInRange("max_step_s", max_step_s, 1.0, 300.0);
}

Calibrator::Calibrator(const CalibrationOptions& options, const ecu::SteeringEcuConfig& ecu, can::CanPort& channel1,
                       can::CanPort& channel2)
    : options_(options),
      ecu_(ecu),
      ch1_(&channel1),
      ch2_(&channel2),
      claim1_(ecu.name, ecu.address, channel1),
      claim2_(ecu.name, ecu.address, channel2),
      loop_(ecu.controller) {
  options_.Validate();
  ecu_.Validate();
  if (options_.setpoints.empty()) {
    for (int sp = 40; sp <= 250; sp += 10) options_.setpoints.push_back(sp);
  }
  std::sort(options_.setpoints.begin(), options_.setpoints.end());
  result_.controller = ecu.controller;
  window_t_.reserve(4096);
  window_y_.reserve(4096);
  slopes_.reserve(4096);
  reps_[0].reserve(kMaxRepeats + 1);
  reps_[1].reserve(kMaxRepeats + 1);
  for (auto* v : {&result_.sine.t_s, &result_.sine.target_deg, &result_.sine.measured_deg, &result_.sine.setpoint}) {
    v->reserve(static_cast<std::size_t>(kSinePeriods / kSineFrequencyHz / ToSeconds(kControlPeriodNs)) + 16);
  }
  const std::size_t rows = static_cast<std::size_t>(options_.setpoints.size() * 2 * 4 + 300) * 100;
  result_.all.t_s.reserve(rows);
  result_.all.target_deg.reserve(rows);
  result_.all.measured_deg.reserve(rows);
  result_.all.setpoint.reserve(rows);
}

void Calibrator::Fail(const std::string& reason) {
  if (finished()) return;
  state_ = CalibratorState::kAborted;
  result_.completed = false;
  result_.abort_reason = reason;
  phase_text_ = "aborted: " + reason;
  move_active_ = false;
}

void Calibrator::Abort(const char* reason) { Fail(reason); }

bool CalibrationResult::AngleGapSuspect() const {
  if (angle_frames < 2) return false;
  const double mean_gap_s = duration_s / static_cast<double>(angle_frames - 1);
  return max_angle_gap_s > 0.020 && max_angle_gap_s > 3.0 * mean_gap_s;
}

void Calibrator::Drain(TimeNs now) {
  can::Frame f;
  TimeNs ts = 0;
  while (ch1_->Receive(f, ts)) claim1_.OnFrame(f, ts);
  while (ch2_->Receive(f, ts)) {
    claim2_.OnFrame(f, ts);
    if (f.extended || f.id != can::kSteeredWheelAngleId) continue;
    const auto d = can::DecodeSteeredWheelAngle(f);
    if (!d) continue;  // a malformed frame is not an angle; the timeout catches a stream of them
    if (!d.value.wheel_angle_deg) {
      pending_fault_ = "the wheel-angle sensor reports \"not available\" (0x105 = 0xFFFF)";
      continue;
    }
    const double a = *d.value.wheel_angle_deg;
    if (!std::isfinite(a) || std::fabs(a) > kMaxSensorDeg) {
      pending_fault_ = fmt::format("wheel angle {} is beyond the sensor's +-{} deg", a, kMaxSensorDeg);
      continue;
    }
    if (state_ == CalibratorState::kRunning) {
      if (result_.angle_frames > 0) {
        result_.max_angle_gap_s = std::max(result_.max_angle_gap_s, ToSeconds(now - angle_time_));
      }
      ++result_.angle_frames;
    }
    have_angle_ = true;
    angle_deg_ = a;
    angle_time_ = now;
    if (move_active_ && move_.kind == MoveKind::kRate && state_ == CalibratorState::kRunning) {
      const double rel = (a - options_.centre_deg) * move_.sign;
      if (rel >= -options_.window_deg && rel <= options_.window_deg && window_t_.size() < window_t_.capacity()) {
        window_t_.push_back(ToSeconds(now - confirm_time_));
        window_y_.push_back(a);
      }
    }
  }
}

void Calibrator::Send(TimeNs now, int setpoint) {
  setpoint_ = setpoint;
  if (!claim2_.CanSend(now)) return;
  const int valve = ecu_.extend_is_left ? setpoint : -setpoint;
  if (ch2_->Send(can::Encode(can::AuxValveCommandFromSetPoint(valve, ecu_.valve_number), claim2_.address()), now)) {
    ++commands_sent_;
  }
}

void Calibrator::Confirm(TimeNs now) {
  if (state_ != CalibratorState::kReady) return;
  const double off = angle_deg_ - options_.centre_deg;
  if (std::fabs(off) > options_.limit_deg - 1.0) {
    Fail(fmt::format("the wheel is at {}, more than --limit {} - 1 deg from --centre {} deg: steer it nearer the "
                     "centre by hand first",
                     Deg(angle_deg_), options_.limit_deg, options_.centre_deg));
    return;
  }
  state_ = CalibratorState::kRunning;
  confirm_time_ = now;
  phase_ = Phase::kDeadBand;
  Plan();
}

void Calibrator::Tick(TimeNs now) {
  if (!started_) {
    started_ = true;
    claim1_.Start(now);
    claim2_.Start(now);
    next_control_ = now;
    first_tick_ = now;
  }
  Drain(now);
  claim1_.Tick(now);
  claim2_.Tick(now);
  if (claim1_.state() == can::AddressClaimer::State::kCannotClaim ||
      claim2_.state() == can::AddressClaimer::State::kCannotClaim) {
    Fail(fmt::format("address 0x{:02X} lost to another node (is `ehsteer ecu` running?)", ecu_.address));
  }
  if (state_ == CalibratorState::kClaiming && claim1_.CanSend(now) && claim2_.CanSend(now) && have_angle_) {
    state_ = CalibratorState::kReady;
    phase_text_ = "ready: waiting for the operator";
  }
  if (now < next_control_) return;
  next_control_ += kControlPeriodNs;
  if (next_control_ <= now) next_control_ = now + kControlPeriodNs;  // after a pause (the prompt)
  if (state_ == CalibratorState::kRunning) Control(now);
  if (state_ != CalibratorState::kRunning) setpoint_ = 0;
  Send(now, setpoint_);
}

void Calibrator::Control(TimeNs now) {
  const double t = ToSeconds(now - confirm_time_);
  result_.duration_s = t;
  const TimeNs last = std::max(angle_time_, confirm_time_);
  if (now - last > FromSeconds(options_.wheel_timeout_s)) {
    Fail(fmt::format("no wheel angle (0x105) for {:.0f} ms (--wheel-timeout {} s)", ToSeconds(now - last) * 1e3,
                     options_.wheel_timeout_s));
    return;
  }
  if (!pending_fault_.empty()) {
    Fail(pending_fault_);
    return;
  }
  const double off = angle_deg_ - options_.centre_deg;
  if (std::fabs(off) > options_.limit_deg) {
    Fail(fmt::format("the wheel reached {}, beyond --centre {} +- --limit {} deg", Deg(angle_deg_),
                     options_.centre_deg, options_.limit_deg));
    return;
  }
  const int sp = move_active_ ? StepMove(t) : 0;
  if (state_ != CalibratorState::kRunning) return;
  setpoint_ = sp;
  auto& all = result_.all;
  if (all.t_s.size() < all.t_s.capacity()) {
    all.t_s.push_back(t);
    all.measured_deg.push_back(angle_deg_);
    all.setpoint.push_back(sp);
    all.target_deg.push_back(move_.kind == MoveKind::kPosition || move_.kind == MoveKind::kSine
                                 ? move_.target_deg
                                 : std::numeric_limits<double>::quiet_NaN());
  }
}

void Calibrator::BeginMove(const Move& m, double t_s) {
  move_ = m;
  move_active_ = true;
  move_start_s_ = t_s;
  move_start_deg_ = angle_deg_;
  settled_ref_ = false;
  in_tolerance_since_s_ = -1.0;
  window_t_.clear();
  window_y_.clear();
  pulse_commands_ = 0;
  if (m.kind == MoveKind::kSine) {
    control::SteeringControllerParams p = CalibratedController(result_);
    p.dead_time = false;
    p.static_friction = false;
    loop_ = control::SteeringController(p);
    sine_start_s_ = t_s;
  }
}

int Calibrator::StepMove(double t) {
  const double dt = t - move_start_s_;
  const double moved = (angle_deg_ - move_start_deg_) * move_.sign;
  const auto against = [&] {
    if (moved < -options_.manual_input_deg) {
      Fail(fmt::format("the wheel moved {:.2f} deg against the valve command ({}, set-point {:.0f}): steering-wheel "
                       "input? (--manual-input {} deg)",
                       -moved, DirName(move_.sign), move_.setpoint, options_.manual_input_deg));
      return true;
    }
    return false;
  };
  switch (move_.kind) {
    case MoveKind::kSettle: {
      // The valve's own motion ends when the wheel has come to rest (under a load the cylinder
      // can creep on for a while after the block): from then on any motion is not the valve's.
      const bool still = dt >= kCoastS && std::fabs(angle_deg_ - coast_ref_deg_) < kRestDegPerTick;
      coast_ref_deg_ = angle_deg_;
      if (!settled_ref_ && (still || dt >= kMaxCoastS)) {
        settled_ref_ = true;
        settled_deg_ = angle_deg_;
        settled_at_s_ = dt;
      }
      if (settled_ref_ && std::fabs(angle_deg_ - settled_deg_) > options_.manual_input_deg) {
        Fail(fmt::format("the wheel moved {:.2f} deg with the valve blocked: steering-wheel input? (--manual-input {} "
                         "deg)",
                         angle_deg_ - settled_deg_, options_.manual_input_deg));
        return 0;
      }
      if (settled_ref_ && dt >= std::max(move_.duration_s, settled_at_s_ + kPositionHoldS)) EndMove(last_moved_, t);
      return 0;
    }
    case MoveKind::kPosition: {
      const double e = move_.target_deg - angle_deg_;
      if (std::fabs(e) <= options_.position_tolerance_deg) {
        if (in_tolerance_since_s_ < 0) in_tolerance_since_s_ = t;
        if (t - in_tolerance_since_s_ >= kPositionHoldS) EndMove(true, t);
        return 0;
      }
      in_tolerance_since_s_ = -1.0;
      if (dt > kPositionMaxS) {
        Fail(fmt::format("could not bring the wheel to {} within {} s (it is at {})", Deg(move_.target_deg),
                         kPositionMaxS, Deg(angle_deg_)));
        return 0;
      }
      const int s = e > 0 ? 1 : -1;
      const auto& db = Dir(s).dead_band_setpoint;
      const double base = db ? *db : 40.0;
      return static_cast<int>(std::lround(s * std::min(kPositionMaxSetpoint, base + kPositionGainPerDeg * std::fabs(e))));
    }
    case MoveKind::kHold:
      if (against()) return 0;
      if (moved >= options_.motion_threshold_deg) {
        EndMove(true, t);
        return 0;
      }
      if (dt >= move_.duration_s) {
        EndMove(false, t);
        return 0;
      }
      return static_cast<int>(std::lround(move_.sign * move_.setpoint));
    case MoveKind::kPulse:
      if (against()) return 0;
      if (moved >= options_.motion_threshold_deg) {
        EndMove(true, t);
        return 0;
      }
      if (dt >= move_.duration_s + options_.pulse_watch_s) {
        EndMove(false, t);
        return 0;
      }
      // The pulse: sf_duration_s as a count of commands (one per control period), so a late
      // wake-up of this process does not lengthen or shorten it.
      if (pulse_commands_ < std::max<long>(1, std::lround(move_.duration_s / ToSeconds(kControlPeriodNs)))) {
        ++pulse_commands_;
        return static_cast<int>(std::lround(move_.sign * move_.setpoint));
      }
      return 0;
    case MoveKind::kRate:
      if (against()) return 0;
      if ((angle_deg_ - options_.centre_deg) * move_.sign >= options_.window_deg) {
        EndMove(true, t);
        return 0;
      }
      if (dt >= options_.max_step_s) {
        EndMove(false, t);
        return 0;
      }
      return static_cast<int>(std::lround(move_.sign * move_.setpoint));
    case MoveKind::kSine: {
      const double ts = t - sine_start_s_;
      const double w = 2.0 * std::numbers::pi * kSineFrequencyHz;
      move_.target_deg = options_.centre_deg + kSineAmplitudeDeg * std::sin(w * ts);
      control::SteeringControllerInputs in;
      in.target_deg = move_.target_deg;
      in.measured_deg = angle_deg_;
      in.engaged = true;
      in.target_rate_deg_s = kSineAmplitudeDeg * w * std::cos(w * ts);
      const auto o = loop_.Step(in, ToSeconds(kControlPeriodNs));
      if (ts >= kSineRunInS && result_.sine.t_s.size() < result_.sine.t_s.capacity()) {
        auto& s = result_.sine;
        s.t_s.push_back(ts);
        s.target_deg.push_back(move_.target_deg);
        s.measured_deg.push_back(angle_deg_);
        s.setpoint.push_back(o.setpoint);
      }
      if (ts >= kSineRunInS + kSinePeriods / kSineFrequencyHz) {
        EndMove(true, t);
        return 0;
      }
      return static_cast<int>(std::lround(o.setpoint));
    }
  }
  return 0;
}

void Calibrator::EndMove(bool moved, double t_s) {
  const Move done = move_;
  move_active_ = false;
  if (done.kind == MoveKind::kSettle) {
    after_settle_ = false;
    Plan();
    return;
  }
  if (done.kind == MoveKind::kPosition) {
    Plan();
    return;
  }
  last_moved_ = moved;
  auto& dir = Dir(done.sign);
  Search& s = search_[done.sign > 0 ? 0 : 1];
  if (done.kind == MoveKind::kHold || done.kind == MoveKind::kPulse) {
    if (moved) {
      s.hi = done.setpoint;
      s.have_hi = true;
    } else {
      s.lo = done.setpoint;
    }
  } else if (done.kind == MoveKind::kRate) {
    ValvePoint p{done.setpoint, std::nullopt};
    if (moved && window_t_.size() >= 4) {
      // Median of the slopes between sample i and sample i + n/2 (each spans half the window):
      // a burst of late samples (a busy bus or host) moves a few of them, not the median.
      const std::size_t n = window_t_.size(), h = n / 2;
      slopes_.clear();
      for (std::size_t i = 0; i + h < n; ++i) {
        const double dt = window_t_[i + h] - window_t_[i];
        if (dt > 1e-3) slopes_.push_back((window_y_[i + h] - window_y_[i]) / dt);
      }
      if (!slopes_.empty()) {
        auto mid = slopes_.begin() + static_cast<std::ptrdiff_t>(slopes_.size() / 2);
        std::nth_element(slopes_.begin(), mid, slopes_.end());
        p.rate_deg_s = std::fabs(*mid);
      }
    }
    // Repeats of a set-point (PlanRates) replace its point by the median of its measurements.
    auto& reps = reps_[done.sign > 0 ? 0 : 1];
    if (p.rate_deg_s && reps.size() < reps.capacity()) reps.push_back(*p.rate_deg_s);
    if (repeats_ == 0 || dir.points.empty()) {
      dir.points.push_back(p);
    } else if (!reps.empty()) {
      std::vector<double>& m = slopes_;  // scratch, reserved
      m.assign(reps.begin(), reps.end());
      auto mid = m.begin() + static_cast<std::ptrdiff_t>(m.size() / 2);
      std::nth_element(m.begin(), mid, m.end());
      dir.points.back().rate_deg_s = m.size() % 2 == 1 ? *mid : 0.5 * (*mid + *std::max_element(m.begin(), mid));
    }
  } else if (done.kind == MoveKind::kSine) {
    const auto& s2 = result_.sine;
    const auto lag = LagS(s2.t_s, s2.target_deg, s2.measured_deg, kSineMaxLagS);
    if (!lag) {
      Fail("dead time: no lag of the steered angle behind the sine target was found");
      return;
    }
    result_.tau_dt_s = *lag;
    phase_ = Phase::kEnd;
  }
  after_settle_ = true;
  BeginMove(Move{MoveKind::kSettle, done.sign, 0.0, 0.0, options_.settle_s}, t_s);
}

void Calibrator::Plan() {
  if (state_ != CalibratorState::kRunning) return;
  if (phase_ == Phase::kDeadBand) PlanDeadBand();
  if (state_ != CalibratorState::kRunning || move_active_) return;
  if (phase_ == Phase::kImpulse) PlanImpulse();
  if (state_ != CalibratorState::kRunning || move_active_) return;
  if (phase_ == Phase::kRates) PlanRates();
  if (state_ != CalibratorState::kRunning || move_active_) return;
  if (phase_ == Phase::kDeadTime) {
    const double t = result_.duration_s;
    if (std::fabs(angle_deg_ - options_.centre_deg) > options_.position_tolerance_deg && !rate_positioned_) {
      rate_positioned_ = true;
      BeginMove(Move{MoveKind::kPosition, 1, 0.0, options_.centre_deg, 0.0}, t);
      return;
    }
    phase_text_ = "dead time: closed-loop sine, 5 deg at 0.25 Hz";
    BeginMove(Move{MoveKind::kSine, 1, 0.0, options_.centre_deg, 0.0}, t);
    return;
  }
  if (phase_ == Phase::kEnd) Finish();
}

bool Calibrator::RecentreForProbe(double t_s) {
  if (std::fabs(angle_deg_ - options_.centre_deg) > kRecentreDeg) {
    BeginMove(Move{MoveKind::kPosition, 1, 0.0, options_.centre_deg, 0.0}, t_s);
    return true;
  }
  return false;
}

Calibrator::Search& Calibrator::NextSearch() {
  // Alternate the directions so that the wheel stays near the centre.
  search_dir_ = 1 - search_dir_;
  if (search_[search_dir_].done) search_dir_ = 1 - search_dir_;
  return search_[search_dir_];
}

void Calibrator::PlanDeadBand() {
  const double t = result_.duration_s;
  for (int k = 0; k < 2; ++k) {
    Search& s = search_[k];
    if (s.done) continue;
    const int sign = SearchSign(k);
    if (s.have_hi && s.hi - s.lo <= 1.0) {
      s.done = true;
      Dir(sign).dead_band_setpoint = s.hi;
      continue;
    }
  }
  if (search_[0].done && search_[1].done) {
    phase_ = Phase::kImpulse;
    for (int k = 0; k < 2; ++k) {
      const double db = *Dir(SearchSign(k)).dead_band_setpoint;
      search_[k] = Search{db, 250.0, false, false, 250.0};
    }
    return;
  }
  if (RecentreForProbe(t)) return;
  Search& s = NextSearch();
  const int sign = SearchSign(search_dir_);
  double sp;
  if (!s.have_hi) {
    sp = s.lo <= 0.0 ? kDeadBandFirst : s.lo + kDeadBandStep;
    if (sp > kDeadBandGiveUp) {
      Fail(fmt::format("dead band, {}: no motion up to set-point {:.0f} (is the valve in automatic mode, the "
                       "pump running?)",
                       DirName(sign), s.lo));
      return;
    }
  } else {
    sp = std::floor((s.lo + s.hi) / 2.0);
    if (sp <= s.lo) sp = s.lo + 1.0;
  }
  phase_text_ = fmt::format("dead band {}: holding set-point {:.0f}", DirName(sign), sp);
  BeginMove(Move{MoveKind::kHold, sign, sp, 0.0, options_.probe_hold_s}, t);
}

void Calibrator::PlanImpulse() {
  const double t = result_.duration_s;
  for (int k = 0; k < 2; ++k) {
    Search& s = search_[k];
    if (s.done) continue;
    const int sign = SearchSign(k);
    const bool tried_max = s.lo >= 250.0 || s.have_hi;
    if (tried_max && (!s.have_hi || s.hi - s.lo <= kImpulseResolution)) {
      s.done = true;
      if (s.have_hi) Dir(sign).breakaway_pulse = s.hi;
    }
  }
  if (search_[0].done && search_[1].done) {
    double impulse = 0.0;
    for (int sign : {1, -1}) {
      const auto& d = Dir(sign);
      impulse = std::max(impulse, d.breakaway_pulse.value_or(250.0) - *d.dead_band_setpoint);
    }
    result_.sf_impulse = std::clamp(impulse, 0.0, 250.0);
    phase_ = Phase::kRates;
    rate_index_ = 0;
    rate_sign_ = 1;
    rate_positioned_ = false;
    return;
  }
  if (RecentreForProbe(t)) return;
  Search& s = NextSearch();
  const int sign = SearchSign(search_dir_);
  // The largest pulse first (does any break away?), then bisection between db and the best.
  const bool tried_max = s.have_hi || s.lo >= 250.0;
  const double sp = tried_max ? std::round((s.lo + s.hi) / 2.0) : 250.0;
  if (!tried_max) s.hi = 250.0;
  phase_text_ = fmt::format("static friction {}: pulse {:.0f} for {:.2f} s", DirName(sign), sp,
                            ecu_.controller.sf_duration_s);
  BeginMove(Move{MoveKind::kPulse, sign, sp, 0.0, std::max(ecu_.controller.sf_duration_s, 0.01)}, t);
}

void Calibrator::PlanRates() {
  const double t = result_.duration_s;
  // A set-point whose two directions disagree by more than kPairSpread (or one gave no rate) is
  // measured again, up to kMaxRepeats times: a host or bus hiccup moves one measurement, not the
  // median of three. A truly asymmetric valve costs the repeats and keeps its asymmetry.
  if (rate_sign_ > 0 && !rate_positioned_ && rate_index_ > 0 && !pair_checked_) {
    const auto& l = result_.left.points.back().rate_deg_s;
    const auto& r = result_.right.points.back().rate_deg_s;
    const bool agree = l && r && std::fabs(*l - *r) <= kPairSpread * 0.5 * (*l + *r);
    const bool none = !l && !r;  // below the dead band both ways: nothing to repeat
    if (!agree && !none && repeats_ < kMaxRepeats) {
      ++repeats_;
      ++result_.rate_repeats;
      --rate_index_;
    } else {
      pair_checked_ = true;
    }
  }
  if (pair_checked_ && rate_sign_ > 0 && !rate_positioned_) {
    repeats_ = 0;
    reps_[0].clear();
    reps_[1].clear();
    pair_checked_ = false;
  }
  if (rate_index_ >= options_.setpoints.size()) {
    for (int sign : {1, -1}) {
      auto& d = Dir(sign);
      d.fit = FitValveTransform(d.points);
      if (!d.points.empty() && d.points.back().rate_deg_s) d.max_rate_deg_s = d.points.back().rate_deg_s;
    }
    std::vector<ValvePoint> pooled = result_.left.points;
    pooled.insert(pooled.end(), result_.right.points.begin(), result_.right.points.end());
    result_.fit = FitValveTransform(pooled);
    if (result_.fit.points_used < 3 || result_.fit.a <= 0.0) {
      Fail(fmt::format("valve fit: only {} set-points gave a steady rate", result_.fit.points_used));
      return;
    }
    if (!result_.left.max_rate_deg_s || !result_.right.max_rate_deg_s) {
      Fail(fmt::format("maximum rate: set-point {:.0f} gave no steady rate in one direction",
                       options_.setpoints.back()));
      return;
    }
    result_.max_rate_deg_s = 0.5 * (*result_.left.max_rate_deg_s + *result_.right.max_rate_deg_s);
    result_.controller = CalibratedController(result_);
    phase_ = options_.dead_time ? Phase::kDeadTime : Phase::kEnd;
    rate_positioned_ = false;
    return;
  }
  const double sp = options_.setpoints[rate_index_];
  if (!rate_positioned_) {
    rate_positioned_ = true;
    phase_text_ = fmt::format("rate {} set-point {:.0f}: to the start", DirName(rate_sign_), sp);
    BeginMove(Move{MoveKind::kPosition, rate_sign_, 0.0, options_.centre_deg - rate_sign_ * options_.start_deg, 0.0},
              t);
    return;
  }
  phase_text_ = fmt::format("rate {} set-point {:.0f}", DirName(rate_sign_), sp);
  BeginMove(Move{MoveKind::kRate, rate_sign_, sp, 0.0, 0.0}, t);
  rate_positioned_ = false;
  if (rate_sign_ < 0) ++rate_index_;
  rate_sign_ = -rate_sign_;
}

void Calibrator::Finish() {
  state_ = CalibratorState::kDone;
  result_.completed = true;
  result_.controller = CalibratedController(result_);
  phase_text_ = "done";
  move_active_ = false;
}

control::SteeringControllerParams CalibratedController(const CalibrationResult& r) {
  control::SteeringControllerParams p = r.controller;
  if (r.fit.a > 0.0) {
    p.transform_a = std::clamp(r.fit.a, 0.01, 250.0);
    p.transform_b_per_deg_s = std::clamp(r.fit.b_per_deg_s, 0.0, 10.0);
  }
  if (r.max_rate_deg_s > 0.0) p.max_rate_deg_s = r.max_rate_deg_s;
  p.sf_impulse = r.sf_impulse;
  if (r.tau_dt_s) p.tau_dt_s = *r.tau_dt_s;
  return p;
}

std::vector<std::string> ControllerSettings(const CalibrationResult& r) {
  const auto p = CalibratedController(r);
  std::vector<std::string> s = {
      fmt::format("controller.transform_a={:.6g}", p.transform_a),
      fmt::format("controller.transform_b_per_deg_s={:.6g}", p.transform_b_per_deg_s),
      fmt::format("controller.max_rate_deg_s={:.6g}", p.max_rate_deg_s),
      fmt::format("controller.sf_impulse={:.6g}", p.sf_impulse),
  };
  if (r.tau_dt_s) s.push_back(fmt::format("controller.tau_dt_s={:.6g}", *r.tau_dt_s));
  return s;
}

std::string ControllerConfigToml(const CalibrationResult& r, const std::string& origin) {
  const auto p = CalibratedController(r);
  std::string text = "# Written by `ehsteer calibrate` (docs/calibrate.md) from " + origin + ".\n";
  text += fmt::format("# Inverse valve transform: setpoint = a exp(b rate), R2 = {:.4f} over {} points;\n",
                      r.fit.r2, r.fit.points_used);
  text += fmt::format("# dead band left {} / right {} set-point units; breakaway pulse left {} / right {}.\n",
                      r.left.dead_band_setpoint.value_or(NAN), r.right.dead_band_setpoint.value_or(NAN),
                      r.left.breakaway_pulse.value_or(NAN), r.right.breakaway_pulse.value_or(NAN));
  text += "# `ehsteer ecu --config THIS_FILE --can1 SPEC --can2 SPEC` takes it as it is.\n";
  text += "name = \"calibrated\"\n";
  text += "description = \"controller calibrated by ehsteer calibrate\"\n\n[controller]\n";
  text += fmt::format("kp_per_s = {:.6g}\n", p.kp_per_s);
  text += fmt::format("max_rate_deg_s = {:.6g}\n", p.max_rate_deg_s);
  text += fmt::format("dead_time = {}\n", p.dead_time ? "true" : "false");
  if (r.tau_dt_s) {
    text += fmt::format("tau_dt_s = {:.6g}\n", *r.tau_dt_s);
  } else {
    text += "# tau_dt_s: not identified (--no-dead-time); give it with --set controller.tau_dt_s=S\n";
  }
  text += fmt::format("dead_band = {}\n", p.dead_band ? "true" : "false");
  text += fmt::format("transform_a = {:.6g}\n", p.transform_a);
  text += fmt::format("transform_b_per_deg_s = {:.6g}\n", p.transform_b_per_deg_s);
  text += fmt::format("static_friction = {}\n", p.static_friction ? "true" : "false");
  text += fmt::format("sf_threshold_deg = {:.6g}\n", p.sf_threshold_deg);
  text += fmt::format("sf_impulse = {:.6g}\n", p.sf_impulse);
  text += fmt::format("sf_duration_s = {:.6g}\n", p.sf_duration_s);
  return text;
}

CalibrationResult CalibrateOnTwin(const Scenario& scenario, const TwinCalibrationOptions& options) {
  // A HIL load given as a peak is an orifice found on the scenario's own target (runner.h), as
  // the plant process does; the calibration then runs against that orifice.
  Scenario loaded = scenario;
  if (loaded.sim.load.kind == sim::LoadKind::kHil && loaded.sim.load.orifice_area_mm2 <= 0.0 &&
      loaded.sim.load.peak_load_n > 0.0) {
    ResolveLoadOrifice(loaded);
  }
  sim::SimConfig c = loaded.sim;
  c.system = sim::SteeringSystem::kEhpv;
  c.field.path.kind = sim::PathKind::kNone;
  c.target = sim::TargetProfile{};  // the rig's target source sends a constant; nobody listens
  c.target.offset_deg = c.initial_angle_deg;  // the rig validates the config it is built with
  can::VirtualBus bus1(sim::ChannelParams(1));
  can::VirtualBus bus2(sim::ChannelParams(2));
  sim::HilRig rig(c, bus1, bus2, /*with_ecu=*/false);
  can::VirtualBusPort port1(bus1), port2(bus2);
  Calibrator cal(options.calibration, c.ecu, port1, port2);
  const TimeNs dt = rig.step_ns();
  const TimeNs end = FromSeconds(options.max_duration_s);
  for (TimeNs t = 0; t < end && !cal.finished(); t += kNsPerMs) {
    bus1.AdvanceTo(t);
    bus2.AdvanceTo(t);
    rig.ServiceNodes(t);
    cal.Tick(t + FromSeconds(c.ecu_phase_s));
    if (cal.state() == CalibratorState::kReady) cal.Confirm(t);
    for (TimeNs s = 0; s < kNsPerMs; s += dt) rig.StepPlant(t + s);
  }
  if (!cal.finished()) cal.Abort("the calibration did not end within its simulated time limit");
  return cal.result();
}

namespace {

std::string Num(const std::optional<double>& v, const char* f = "{:.1f}") {
  return v ? fmt::format(fmt::runtime(f), *v) : std::string("n/a");
}

}  // namespace

std::vector<std::string> WriteCalibrationReport(const CalibrationResult& r, const std::string& out_dir,
                                                const std::string& origin, const std::string& extra_markdown) {
  namespace fs = std::filesystem;
  fs::create_directories(out_dir);
  const auto path = [&](const char* name) { return (fs::path(out_dir) / name).string(); };
  std::vector<std::string> written;
  const auto write = [&](const std::string& p, const std::string& text) {
    std::ofstream f(p);
    if (!f) throw std::runtime_error("cannot write " + p);
    f << text;
    written.push_back(p);
  };
  if (r.completed) write(path("calibration.toml"), ControllerConfigToml(r, origin));

  // Points, fits and residuals, one row per measured point, x = its steady rate; the other
  // direction's columns are NaN (gnuplot skips them).
  const auto fit_at = [](const ValveFit& f, double rate) { return f.a * std::exp(f.b_per_deg_s * rate); };
  const auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{:.5f}", v) : std::string("NaN"); };
  std::string csv = "rate_deg_s,setpoint_left,fit_left,setpoint_right,fit_right,fit_pooled,resid_left,resid_right\n";
  for (const auto* d : {&r.left, &r.right}) {
    for (const auto& p : d->points) {
      if (!p.rate_deg_s) continue;
      const double rate = *p.rate_deg_s;
      const double own = d->fit.a > 0 ? fit_at(d->fit, rate) : NAN;
      const double pooled = r.fit.a > 0 ? fit_at(r.fit, rate) : NAN;
      const double resid = r.fit.a > 0 ? std::log(p.setpoint) - std::log(pooled) : NAN;
      const bool left = d->sign > 0;
      csv += fmt::format("{},{},{},{},{},{},{},{}\n", cell(rate), cell(left ? p.setpoint : NAN), cell(left ? own : NAN),
                         cell(left ? NAN : p.setpoint), cell(left ? NAN : own), cell(pooled),
                         cell(left ? resid : NAN), cell(left ? NAN : resid));
    }
  }
  write(path("calibration-valve.csv"), csv);
  const std::size_t n = std::max(r.left.points.size(), r.right.points.size());
  std::string sine = "time_s,target_deg,measured_deg,setpoint\n";
  for (std::size_t i = 0; i < r.sine.t_s.size(); ++i) {
    sine += fmt::format("{:.3f},{:.4f},{:.4f},{:.1f}\n", r.sine.t_s[i], r.sine.target_deg[i], r.sine.measured_deg[i],
                        r.sine.setpoint[i]);
  }
  write(path("calibration-sine.csv"), sine);
  std::string all = "time_s,target_deg,measured_deg,setpoint\n";
  for (std::size_t i = 0; i < r.all.t_s.size(); ++i) {
    all += fmt::format("{:.3f},{:.4f},{:.4f},{:.0f}\n", r.all.t_s[i], r.all.target_deg[i], r.all.measured_deg[i],
                       r.all.setpoint[i]);
  }
  write(path("calibration-run.csv"), all);

  std::vector<std::string> plot_notes;
  const auto try_plot = [&](const std::string& out, auto&& draw) {
    try {
      draw();
      written.push_back(out);
    } catch (const std::exception& e) {
      plot_notes.push_back(fmt::format("{} not drawn: {}", fs::path(out).filename().string(), e.what()));
    }
  };
  if (GnuplotAvailable()) {
    const std::string valve_svg = path("calibration-valve.svg");
    try_plot(valve_svg, [&] {
      PlotSpec s;
      s.csv_path = path("calibration-valve.csv");
      s.time_column = "rate_deg_s";
      s.xlabel = "steady steering rate (deg/s)";
      s.title = "set-point per steady rate, both directions, and the fits setpoint = a exp(b rate)";
      s.panels = {{"measured and fitted", "set-point",
                   {{"left (+), measured", "setpoint_left", "x1y1", "points pt 7"},
                    {"left fit", "fit_left", "x1y1", "lines"},
                    {"right (-), measured", "setpoint_right", "x1y1", "points pt 5"},
                    {"right fit", "fit_right", "x1y1", "lines dt 2"},
                    {"pooled fit (the controller's transform)", "fit_pooled", "x1y1", "points pt 6"}}},
                  {"residuals of the pooled fit, ln(set-point) - ln(a exp(b rate))", "residual",
                   {{"left (+)", "resid_left", "x1y1", "points pt 7"}, {"right (-)", "resid_right", "x1y1", "points pt 5"}}}};
      s.output_path = valve_svg;
      RenderPlot(s);
    });
    if (!r.sine.t_s.empty()) {
      const std::string sine_svg = path("calibration-sine.svg");
      try_plot(sine_svg, [&] {
        PlotSpec s;
        s.csv_path = path("calibration-sine.csv");
        s.title = "dead-time loop: identified transform, dead-band term on, DT and SF off";
        s.panels = {{"target and measured angle", "angle (deg)", {{"target", "target_deg"}, {"measured", "measured_deg"}}},
                    {"set-point", "set-point", {{"set-point", "setpoint"}}}};
        s.output_path = sine_svg;
        RenderPlot(s);
      });
    }
    const std::string run_svg = path("calibration-run.svg");
    try_plot(run_svg, [&] {
      PlotSpec s;
      s.csv_path = path("calibration-run.csv");
      s.title = "the whole calibration run";
      s.panels = {{"measured angle", "angle (deg)", {{"measured", "measured_deg"}, {"position / sine target", "target_deg"}}},
                  {"set-point sent", "set-point", {{"set-point", "setpoint"}}}};
      s.width_px = 1200;
      s.output_path = run_svg;
      RenderPlot(s);
    });
  } else {
    plot_notes.push_back("gnuplot not found: no plots drawn");
  }

  // Markdown report. User text (origin) is written as code, its control characters escaped.
  std::string md = "# Calibration report\n\n";
  md += "Source: `" + Printable(origin) + "`\n\n";
  md += r.completed ? "Result: **completed**\n\n" : "Result: **aborted**: " + Printable(r.abort_reason) + "\n\n";
  md += "| quantity | left (+) | right (-) | used by the controller |\n|---|---|---|---|\n";
  md += fmt::format("| dead band (set-point) | {} | {} | (transform a) |\n", Num(r.left.dead_band_setpoint, "{:.0f}"),
                    Num(r.right.dead_band_setpoint, "{:.0f}"));
  md += fmt::format("| breakaway pulse (set-point, {:.2f} s) | {} | {} | sf_impulse = {:.1f} |\n",
                    r.controller.sf_duration_s, Num(r.left.breakaway_pulse, "{:.0f}"),
                    Num(r.right.breakaway_pulse, "{:.0f}"), r.sf_impulse);
  md += fmt::format("| maximum rate (deg/s) | {} | {} | max_rate_deg_s = {:.2f} |\n", Num(r.left.max_rate_deg_s, "{:.2f}"),
                    Num(r.right.max_rate_deg_s, "{:.2f}"), r.max_rate_deg_s);
  md += fmt::format("| fit a | {:.3f} | {:.3f} | transform_a = {:.3f} |\n", r.left.fit.a, r.right.fit.a, r.fit.a);
  md += fmt::format("| fit b (per deg/s) | {:.5f} | {:.5f} | transform_b_per_deg_s = {:.5f} |\n",
                    r.left.fit.b_per_deg_s, r.right.fit.b_per_deg_s, r.fit.b_per_deg_s);
  md += fmt::format("| fit R2 (points) | {:.4f} ({}) | {:.4f} ({}) | {:.4f} ({}) |\n", r.left.fit.r2,
                    r.left.fit.points_used, r.right.fit.r2, r.right.fit.points_used, r.fit.r2, r.fit.points_used);
  md += fmt::format("| dead time, sine-lag (s) | | | tau_dt_s = {} |\n\n", Num(r.tau_dt_s, "{:.3f}"));
  md += "Steady rate per set-point (deg/s):\n\n| set-point | left (+) | right (-) |\n|---|---|---|\n";
  for (std::size_t i = 0; i < n; ++i) {
    const ValvePoint* l = i < r.left.points.size() ? &r.left.points[i] : nullptr;
    const ValvePoint* rt = i < r.right.points.size() ? &r.right.points[i] : nullptr;
    md += fmt::format("| {:.0f} | {} | {} |\n", l ? l->setpoint : rt->setpoint, l ? Num(l->rate_deg_s, "{:.2f}") : "",
                      rt ? Num(rt->rate_deg_s, "{:.2f}") : "");
  }
  md += fmt::format("\nSet-points measured again (directions more than 10 % apart): {}. Calibration time: {:.1f} s.\n",
                    r.rate_repeats, r.duration_s);
  md += fmt::format("Wheel angles received while steering: {}, the longest gap between two {:.1f} ms{}.\n\n",
                    r.angle_frames, r.max_angle_gap_s * 1e3,
                    r.AngleGapSuspect() ? " (SUSPECT: more than 20 ms and three times the mean; measure again)" : "");
  for (const auto& p : written) {
    if (p.ends_with(".svg")) md += "![" + fs::path(p).filename().string() + "](" + fs::path(p).filename().string() + ")\n\n";
  }
  for (const auto& note : plot_notes) md += "Note: " + Printable(note) + "\n\n";
  md += extra_markdown;
  write(path("calibration.md"), md);

  nlohmann::json j;
  j["completed"] = r.completed;
  j["abort_reason"] = r.abort_reason;
  const auto dir_json = [](const DirectionCalibration& d) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : d.points) {
      pts.push_back({{"setpoint", p.setpoint}, {"rate_deg_s", p.rate_deg_s ? nlohmann::json(*p.rate_deg_s) : nullptr}});
    }
    const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    return nlohmann::json{{"dead_band_setpoint", opt(d.dead_band_setpoint)},
                          {"breakaway_pulse", opt(d.breakaway_pulse)},
                          {"max_rate_deg_s", opt(d.max_rate_deg_s)},
                          {"fit", {{"a", d.fit.a}, {"b_per_deg_s", d.fit.b_per_deg_s}, {"r2", d.fit.r2}}},
                          {"points", pts}};
  };
  j["left"] = dir_json(r.left);
  j["right"] = dir_json(r.right);
  j["fit"] = {{"a", r.fit.a}, {"b_per_deg_s", r.fit.b_per_deg_s}, {"r2", r.fit.r2}, {"points", r.fit.points_used}};
  j["max_rate_deg_s"] = r.max_rate_deg_s;
  j["sf_impulse"] = r.sf_impulse;
  j["tau_dt_s"] = r.tau_dt_s ? nlohmann::json(*r.tau_dt_s) : nlohmann::json(nullptr);
  j["duration_s"] = r.duration_s;
  j["rate_repeats"] = r.rate_repeats;
  j["angle_frames"] = r.angle_frames;
  j["max_angle_gap_s"] = r.max_angle_gap_s;
  j["settings"] = ControllerSettings(r);
  write(path("calibration.json"), j.dump(2) + "\n");
  return written;
}

}  // namespace ehsteer::experiments
