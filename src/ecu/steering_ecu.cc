#include "ecu/steering_ecu.h"

#include <algorithm>
#include <cmath>

#include "can/j1939.h"
#include "can/messages.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::ecu {

namespace {
constexpr double kEndStopMarginDeg = 1.0;  // within this of max_steer_angle_deg: at the stop
}  // namespace

void SteeringEcuConfig::Validate() const {
  controller.Validate();
  if (valve_number > can::kMaxValveNumber) {
    ThrowConfigError("ecu.valve_number", fmt::format("{}", valve_number), "must be 0..15");
  }
  // Auxiliary Valve Commands must be at least 10 ms apart (docs/can-database.md 9).
  RequireInRange("ecu.control_period_s", ToSeconds(control_period_ns), 0.010, 1.0);
  RequireInRange("ecu.target_timeout_s", ToSeconds(target_timeout_ns), 0.005, 10.0);
  RequireInRange("ecu.wheel_angle_timeout_s", ToSeconds(wheel_angle_timeout_ns), 0.005, 10.0);
  RequirePositive("ecu.max_wheel_angle_deg", max_wheel_angle_deg);
  RequireInRange("ecu.wheelbase_m", wheelbase_m, 0.5, 10.0);
  RequireInRange("ecu.max_steer_angle_deg", max_steer_angle_deg, 1.0, 80.0);
  RequireInRange("ecu.guidance_timeout_s", ToSeconds(guidance_timeout_ns), 0.01, 10.0);
  RequireInRange("ecu.vt_timeout_s", ToSeconds(vt_timeout_ns), 0.01, 10.0);
  // A deadline must leave time to detect: the check runs once per period, the frame needs
  // kBlockAllowanceNs.
  const TimeNs reaction = control_period_ns + kBlockAllowanceNs;
  const std::pair<const char*, TimeNs> deadlines[] = {{"ecu.target_timeout_s", target_timeout_ns},
                                                      {"ecu.wheel_angle_timeout_s", wheel_angle_timeout_ns},
                                                      {"ecu.guidance_timeout_s", guidance_timeout_ns},
                                                      {"ecu.vt_timeout_s", vt_timeout_ns}};
  for (const auto& [key, t] : deadlines) {
    if (t <= reaction) {
      ThrowConfigError(key, fmt::format("{}", ToSeconds(t)),
                       fmt::format("must exceed ecu.control_period_s + {} ms = {} s (the reaction time)",
                                   kBlockAllowanceNs / kNsPerMs, ToSeconds(reaction)));
    }
  }
  if (vt_address > can::kMaxClaimableAddress) {
    ThrowConfigError("ecu.vt_address", fmt::format("{}", vt_address), "must be 0..253");
  }
  if (target_source_address > can::kMaxClaimableAddress) {
    ThrowConfigError("ecu.target_source_address", fmt::format("{}", target_source_address), "must be 0..253");
  }
  // The plausibility rings hold 128 control steps (>= 1.28 s): every span below fits.
  RequireInRange("ecu.plausibility_motion_deg", plausibility_motion_deg, 0.0, 90.0);
  RequireInRange("ecu.plausibility_fraction", plausibility_fraction, 0.0, 1.0);
  RequireInRange("ecu.plausibility_window_s", plausibility_window_s, 0.02, 0.5);
  RequireInRange("ecu.plausibility_delay_s", plausibility_delay_s, 0.0, 0.5);
  RequireInRange("ecu.plausibility_spool_open_s", plausibility_spool_open_s, 0.001, 2.0);
  RequireInRange("ecu.plausibility_spool_close_s", plausibility_spool_close_s, 0.001, 2.0);
  RequireInRange("ecu.plausibility_open_setpoint", plausibility_open_setpoint, 0.0, 250.0);
  RequireInRange("ecu.plausibility_settle_s", plausibility_settle_s, 0.0, 0.5);
  RequireInRange("ecu.plausibility_gap_s", plausibility_gap_s, 0.0, 0.5);
  RequireInRange("ecu.plausibility_repeat_s", plausibility_repeat_s, 0.0, 0.5);
}

void ClaimTable::OnFrame(const can::Frame& f) {
  if (!f.extended || can::PgnOf(f.id) != can::kAddressClaimedPgn) return;
  const auto claim = can::DecodeAddressClaimed(f);
  if (!claim) return;
  const std::uint64_t name = can::EncodeName(claim.value.name);
  const std::uint8_t source = can::SourceOf(f.id);
  if (source <= can::kMaxClaimableAddress && held_[source] && name_[source] < name) return;  // loses
  for (std::size_t a = 0; a < held_.size(); ++a) {
    if (held_[a] && name_[a] == name) held_[a] = false;  // a NAME holds one address
  }
  if (source > can::kMaxClaimableAddress) return;  // Cannot Claim: it holds none now
  held_[source] = true;
  name_[source] = name;
}

const char* ToString(CommandSource s) {
  return s == CommandSource::kTargetAngle ? "target_angle" : "guidance";
}

const char* ToString(EcuState s) {
  switch (s) {
    case EcuState::kStandby: return "standby";
    case EcuState::kActive: return "active";
    case EcuState::kFault: return "fault";
  }
  return "?";
}

const char* ToString(EcuFault f) {
  switch (f) {
    case EcuFault::kNone: return "none";
    case EcuFault::kTargetTimeout: return "target angle timed out";
    case EcuFault::kWheelAngleTimeout: return "wheel angle timed out";
    case EcuFault::kWheelAngleOutOfRange: return "wheel angle out of range";
    case EcuFault::kWheelAngleNotAvailable: return "wheel angle not available";
    case EcuFault::kNonFiniteInput: return "non-finite input";
    case EcuFault::kGuidanceTimeout: return "guidance command timed out";
    case EcuFault::kAddressLost: return "address lost (cannot claim)";
    case EcuFault::kTargetOutOfRange: return "target angle out of range";
    case EcuFault::kVtTimeout: return "VT switch timed out";
    case EcuFault::kWheelAngleFrozen: return "wheel angle does not follow the valve";
    case EcuFault::kWheelAngleWrongDirection: return "wheel angle moves against the valve";
  }
  return "?";
}

SteeringEcu::SteeringEcu(const SteeringEcuConfig& config, can::CanPort& channel1, can::CanPort& channel2)
    : config_(config),
      ch1_(&channel1),
      ch2_(&channel2),
      claim1_(config.name, config.address, channel1),
      claim2_(config.name, config.address, channel2),
      controller_(config.controller) {
  config_.Validate();
}

void SteeringEcu::Drain() {
  can::Frame f;
  TimeNs ts = 0;
  while (ch1_->Receive(f, ts)) {
    claim1_.OnFrame(f, ts);
    claims1_.OnFrame(f);
    if (f.extended) {
      if (can::PgnOf(f.id) != can::kGuidanceSystemCommandPgn) continue;
      const std::uint8_t dst = can::DestinationOf(f.id);
      if (dst != claim1_.address() && dst != can::kGlobalAddress) continue;
      const std::uint8_t src = can::SourceOf(f.id);
      if (!Accepted(src)) {
        ++status_.rejected_frames;
        continue;
      }
      const auto g = can::DecodeGuidanceSystemCommand(f);
      if (!g) {
        ++status_.malformed_frames;
        continue;
      }
      const bool intended = g.value.status == can::CurvatureCommandStatus::kIntendedForSteering;
      if (src == config_.vt_address) {  // the operator's switch (thesis VT), in either mode
        vt_switch_seen_ = true;
        vt_on_ = intended;
        vt_time_ = ts;
        continue;
      }
      if (config_.command_source != CommandSource::kGuidance) {
        ++status_.rejected_frames;  // only the VT's switch counts in Target Angle mode
        continue;
      }
      have_guidance_ = true;
      guidance_time_ = ts;
      guidance_intended_ = intended;
      const double kappa = g.value.curvature_per_km.value_or(0.0) * 1e-3;  // 1/m, + left
      guidance_angle_deg_ = RadToDeg(std::atan(config_.wheelbase_m * kappa));
      if (!g.value.curvature_per_km) guidance_intended_ = false;
      continue;
    }
    if (f.id != can::kTargetAngleId) continue;  // not ours
    if (!Accepted(config_.target_source_address)) {
      ++status_.rejected_frames;
      continue;
    }
    const auto d = can::DecodeTargetAngle(f);
    if (!d) {
      ++status_.malformed_frames;
      continue;
    }
    auto_steer_on_ = d.value.auto_steer_on;
    // The target's rate from the frames' own timestamps: the control loop's jitter (a period
    // that sees two frames, the next none) must not reach the dead-time feedforward.
    const TimeNs gap = ts - target_time_;
    if (have_target_ && gap >= kNsPerMs && gap <= config_.target_timeout_ns) {
      target_rate_deg_s_ = (d.value.target_angle_deg - status_.target_deg) / ToSeconds(gap);
    } else {
      target_rate_deg_s_ = 0.0;
    }
    status_.target_deg = d.value.target_angle_deg;
    have_target_ = true;
    target_time_ = ts;
  }
  while (ch2_->Receive(f, ts)) {
    claim2_.OnFrame(f, ts);
    if (f.extended || f.id != can::kSteeredWheelAngleId) continue;
    const auto d = can::DecodeSteeredWheelAngle(f);
    if (!d) {
      ++status_.malformed_frames;
      continue;
    }
    angle_available_ = d.value.wheel_angle_deg.has_value();
    if (angle_available_) status_.measured_deg = *d.value.wheel_angle_deg;
    const std::array<std::uint8_t, 2> raw{f.data[0], f.data[1]};
    if (!angle_available_) {
      repeat_since_ = -1;
    } else if (repeat_since_ < 0 || raw != last_raw_) {
      repeat_since_ = ts;  // a new value starts a new run of identical readings
      last_raw_ = raw;
    }
    have_angle_ = true;
    angle_time_ = ts;
  }
}

bool SteeringEcu::Accepted(std::uint8_t source) const {
  if (source == config_.address || !claims1_.Claimed(source)) return false;
  if (config_.accept_names.empty()) return true;
  const std::uint64_t name = claims1_.NameAt(source);
  for (const std::uint64_t n : config_.accept_names) {
    if (n == name) return true;
  }
  return false;
}

bool SteeringEcu::Stale(TimeNs now, TimeNs last, TimeNs timeout) const {
  return now - last > timeout - config_.control_period_ns - kBlockAllowanceNs;
}

bool SteeringEcu::Engaged(TimeNs now) const {
  const bool source_on =
      config_.command_source == CommandSource::kGuidance ? guidance_intended_ : auto_steer_on_;
  // Once a VT has been heard, it must say "on" and keep saying it.
  const bool vt_ok = !vt_switch_seen_ || (vt_on_ && !Stale(now, vt_time_, config_.vt_timeout_ns));
  return source_on && vt_ok;
}

bool SteeringEcu::Claimed(TimeNs now) const { return claim1_.CanSend(now) && claim2_.CanSend(now); }

EcuFault SteeringEcu::CheckInputs(TimeNs now) const {
  using State = can::AddressClaimer::State;
  if (claim1_.state() == State::kCannotClaim || claim2_.state() == State::kCannotClaim) {
    return EcuFault::kAddressLost;
  }
  if (config_.command_source == CommandSource::kGuidance) {
    if (!have_guidance_ || Stale(now, guidance_time_, config_.guidance_timeout_ns)) {
      return EcuFault::kGuidanceTimeout;
    }
  } else if (!have_target_ || Stale(now, target_time_, config_.target_timeout_ns)) {
    return EcuFault::kTargetTimeout;
  }
  if (vt_switch_seen_ && Stale(now, vt_time_, config_.vt_timeout_ns)) return EcuFault::kVtTimeout;
  if (!have_angle_ || Stale(now, angle_time_, config_.wheel_angle_timeout_ns)) {
    return EcuFault::kWheelAngleTimeout;
  }
  if (!angle_available_) return EcuFault::kWheelAngleNotAvailable;
  if (!std::isfinite(status_.measured_deg) || !std::isfinite(status_.target_deg)) {
    return EcuFault::kNonFiniteInput;
  }
  if (std::fabs(status_.measured_deg) > config_.max_wheel_angle_deg) {
    return EcuFault::kWheelAngleOutOfRange;
  }
  // A Target Angle beyond the steering's range is a broken source, not a command to clamp.
  if (config_.command_source == CommandSource::kTargetAngle &&
      std::fabs(status_.target_deg) > config_.max_steer_angle_deg) {
    return EcuFault::kTargetOutOfRange;
  }
  return EcuFault::kNone;
}

void SteeringEcu::PredictSpool(TimeNs now, double dt_s) {
  // The command the valve acts on now: the last one sent at least the reaction delay ago (a
  // valve that got nothing newer holds it).
  const TimeNs delay = FromSeconds(config_.plausibility_delay_s);
  double target = 0.0;
  for (std::size_t i = 0; i < sent_.size(); ++i) {
    const auto& [t, sp] = sent_[(sent_head_ + sent_.size() - 1 - i) % sent_.size()];
    if (t <= 0 && sp == 0) break;  // the ring's unused part
    if (t <= now - delay) {
      target = sp / 250.0;
      break;
    }
  }
  // Rate-limited travel: towards neutral in spool_close_s per full stroke, away in spool_open_s.
  double remaining = dt_s;
  for (int pass = 0; pass < 3 && remaining > 0.0 && spool_ != target; ++pass) {
    const double dir = target > spool_ ? 1.0 : -1.0;
    const bool towards = spool_ != 0.0 && (spool_ > 0.0) != (dir > 0.0);
    const double rate = 1.0 / (towards ? config_.plausibility_spool_close_s : config_.plausibility_spool_open_s);
    const double span = towards ? std::min(std::fabs(target - spool_), std::fabs(spool_)) : std::fabs(target - spool_);
    if (span / rate >= remaining) {
      spool_ += dir * rate * remaining;
      remaining = 0.0;
    } else {
      spool_ = towards && span == std::fabs(spool_) ? 0.0 : spool_ + dir * span;
      remaining -= span / rate;
    }
  }
  const auto& k = config_.controller;
  const double mag = 250.0 * std::fabs(spool_);
  const double rate = mag > k.transform_a ? std::log(mag / k.transform_a) / k.transform_b_per_deg_s : 0.0;
  predicted_deg_ += (spool_ > 0.0 ? rate : -rate) * dt_s;
  // Open one way since open_since_; a closure shorter than plausibility_gap_s (a set-point
  // dipping into the dead band for a step or two) does not restart it, an opening the other
  // way does at once.
  const int sign = mag >= config_.plausibility_open_setpoint && mag > 0.0 ? (spool_ > 0.0 ? 1 : -1) : 0;
  if (sign != 0 && sign != open_sign_) {
    open_sign_ = sign;
    open_since_ = now;
  }
  if (sign != 0) {
    last_open_ = now;
  } else if (open_sign_ != 0 && now - last_open_ > FromSeconds(config_.plausibility_gap_s)) {
    open_sign_ = 0;
  }
  const double m = status_.measured_deg;
  if (open_sign_ != 0 && std::fabs(m) >= config_.max_steer_angle_deg - kEndStopMarginDeg && (m > 0.0) == (open_sign_ > 0)) {
    at_stop_ = now;  // pushed against its end stop: it cannot follow
  }
  samples_[sample_head_] = {now, predicted_deg_, m};
  sample_head_ = (sample_head_ + 1) % samples_.size();
  sample_count_ = std::min(sample_count_ + 1, samples_.size());
}

const SteeringEcu::MotionSample* SteeringEcu::SampleAtOrBefore(TimeNs t) const {
  for (std::size_t i = 0; i < sample_count_; ++i) {
    const MotionSample& s = samples_[(sample_head_ + samples_.size() - 1 - i) % samples_.size()];
    if (s.t <= t) return &s;
  }
  return nullptr;
}

const SteeringEcu::MotionSample* SteeringEcu::SampleAtOrAfter(TimeNs t) const {
  const MotionSample* found = nullptr;
  for (std::size_t i = 0; i < sample_count_; ++i) {
    const MotionSample& s = samples_[(sample_head_ + samples_.size() - 1 - i) % samples_.size()];
    if (s.t < t) break;
    found = &s;
  }
  return found;
}

EcuFault SteeringEcu::CheckPlausibility(TimeNs now) {
  if (config_.plausibility_motion_deg <= 0.0 || open_sign_ == 0) return EcuFault::kNone;
  const double sigma = open_sign_;
  const TimeNs settle = FromSeconds(config_.plausibility_settle_s);
  // Judged only once the valve has been open one way long enough and the wheel was free to move.
  const auto judged = [&](TimeNs span) { return now - open_since_ >= span + settle && at_stop_ < now - span; };
  const MotionSample& cur = samples_[(sample_head_ + samples_.size() - 1) % samples_.size()];
  // A reading repeated bit for bit while the valve moves the wheel: a live sensor has noise.
  const TimeNs repeat = FromSeconds(config_.plausibility_repeat_s);
  if (repeat > 0 && repeat_since_ >= 0 && repeat_since_ <= now - repeat && judged(repeat)) {
    const MotionSample* b = SampleAtOrBefore(now - repeat);
    if (b && sigma * (cur.predicted_deg - b->predicted_deg) >= config_.plausibility_motion_deg) {
      return EcuFault::kWheelAngleFrozen;
    }
  }
  const TimeNs window = FromSeconds(config_.plausibility_window_s);
  if (!judged(window)) {
    // Not a whole window yet since the valve opened: a wheel that already runs against it by
    // twice the fraction over a third of a window or more is wrong-signed (a settled, open valve
    // never lets the wheel move the other way; a slow wheel is no reason to fault yet). Twice:
    // the shorter span's share is noisier (its least over the thesis scenarios is +0.01).
    const TimeNs start = std::max(now - window, open_since_ + settle);
    const MotionSample* s = SampleAtOrAfter(start);
    if (!s || now - s->t < window / 3 || at_stop_ >= s->t) return EcuFault::kNone;
    const double e = sigma * (cur.predicted_deg - s->predicted_deg);
    const double o = sigma * (cur.measured_deg - s->measured_deg);
    if (std::isfinite(o) && e >= config_.plausibility_motion_deg && o <= -2.0 * config_.plausibility_fraction * e) {
      return EcuFault::kWheelAngleWrongDirection;
    }
    return EcuFault::kNone;
  }
  const MotionSample* a = SampleAtOrBefore(now - window);
  if (!a) return EcuFault::kNone;
  const double expected = sigma * (cur.predicted_deg - a->predicted_deg);
  const double observed = sigma * (cur.measured_deg - a->measured_deg);
  if (!std::isfinite(observed) || expected < config_.plausibility_motion_deg) return EcuFault::kNone;
  const double f = config_.plausibility_fraction;
  if (observed >= f * expected) return EcuFault::kNone;
  // Against the valve over the window, or over its latest half (a sign flip at the onset makes
  // the reading jump the right way once, then run the wrong way): wrong sign; else frozen.
  const MotionSample* h = SampleAtOrBefore(now - window / 2);
  const bool against_lately =
      h && sigma * (cur.measured_deg - h->measured_deg) <= -f * sigma * (cur.predicted_deg - h->predicted_deg);
  return observed <= -f * expected || against_lately ? EcuFault::kWheelAngleWrongDirection : EcuFault::kWheelAngleFrozen;
}

void SteeringEcu::Control(TimeNs now) {
  const double dt = last_control_ < 0 ? ToSeconds(config_.control_period_ns)
                                      : ToSeconds(now - last_control_);
  last_control_ = now;
  EcuFault fault = CheckInputs(now);
  // The spool the commands sent so far give, against what the wheel did meanwhile.
  PredictSpool(now, dt);
  if (fault == EcuFault::kNone && status_.state == EcuState::kActive) fault = CheckPlausibility(now);
  const bool engaged = Engaged(now);
  const bool command_lost = fault == EcuFault::kTargetTimeout || fault == EcuFault::kGuidanceTimeout ||
                            fault == EcuFault::kVtTimeout;
  if (config_.command_source == CommandSource::kGuidance) status_.target_deg = guidance_angle_deg_;
  status_.limited = std::fabs(status_.target_deg) > config_.max_steer_angle_deg;

  switch (status_.state) {
    case EcuState::kStandby:
      if (engaged && fault == EcuFault::kNone && Claimed(now)) status_.state = EcuState::kActive;
      break;
    case EcuState::kActive:
      if (fault != EcuFault::kNone) {
        status_.state = EcuState::kFault;
        status_.fault = fault;
      } else if (!engaged) {
        status_.state = EcuState::kStandby;
      }
      break;
    case EcuState::kFault:
      // Latched until the operator switches auto-steer off with a fresh command frame; a source
      // that went silent keeps the fault (and the valve blocked) until it speaks again.
      if (!engaged && !command_lost) {
        status_.state = EcuState::kStandby;
        status_.fault = EcuFault::kNone;
      }
      break;
  }

  int setpoint = 0;
  if (status_.state == EcuState::kActive) {
    control::SteeringControllerInputs in;
    in.target_deg = Clamp(status_.target_deg, -config_.max_steer_angle_deg, config_.max_steer_angle_deg);
    if (config_.command_source == CommandSource::kTargetAngle) in.target_rate_deg_s = target_rate_deg_s_;
    in.measured_deg = status_.measured_deg;
    in.engaged = true;
    status_.controller = controller_.Step(in, dt);
    setpoint = static_cast<int>(std::lround(status_.controller.setpoint));
    if (!config_.extend_is_left) setpoint = -setpoint;
  } else {
    control::SteeringControllerInputs in;  // disengaged: resets the compensators' state
    status_.controller = controller_.Step(in, dt);
  }
  status_.setpoint = setpoint;
  if (!claim2_.CanSend(now)) return;  // no address (yet, or any more): send nothing at all
  last_address2_ = claim2_.address();
  const can::Frame frame =
      can::Encode(can::AuxValveCommandFromSetPoint(setpoint, config_.valve_number), claim2_.address());
  if (ch2_->Send(frame, now)) {
    ++status_.commands_sent;
    sent_[sent_head_] = {now, config_.extend_is_left ? setpoint : -setpoint};  // + = left
    sent_head_ = (sent_head_ + 1) % sent_.size();
  } else {
    ++status_.tx_failures;
  }
}

void SteeringEcu::SendMachineStatus(TimeNs now) {
  can::GuidanceMachineStatus m;
  const double kappa = std::tan(DegToRad(status_.measured_deg)) / config_.wheelbase_m;  // 1/m
  if (have_angle_ && angle_available_ && std::isfinite(kappa)) {
    m.estimated_curvature_per_km = kappa * 1e3;
  }
  m.mechanical_system_lockout = can::TwoBitStatus::kNo;
  const bool ready = status_.state != EcuState::kFault && CheckInputs(now) != EcuFault::kWheelAngleTimeout;
  m.steering_system_readiness = ready ? can::TwoBitStatus::kYes : can::TwoBitStatus::kNo;
  m.steering_input_position_status = can::TwoBitStatus::kNotAvailable;
  m.request_reset_command_status =
      status_.state == EcuState::kFault ? can::TwoBitStatus::kYes : can::TwoBitStatus::kNo;
  if (status_.state == EcuState::kFault) {
    m.guidance_limit_status = can::GuidanceLimitStatus::kNonRecoverableFault;
  } else if (status_.limited) {
    // "High"/"low" refer to the wire's right-positive curvature: a left (positive) limit is low.
    m.guidance_limit_status = status_.target_deg > 0 ? can::GuidanceLimitStatus::kLimitedLow
                                                     : can::GuidanceLimitStatus::kLimitedHigh;
  } else {
    m.guidance_limit_status = can::GuidanceLimitStatus::kNotLimited;
  }
  switch (status_.fault) {
    case EcuFault::kNone: m.exit_reason = can::GuidanceExitReason::kAllClear; break;
    case EcuFault::kTargetTimeout:
    case EcuFault::kGuidanceTimeout:
    case EcuFault::kVtTimeout: m.exit_reason = can::GuidanceExitReason::kRemoteCommandTimeout; break;
    case EcuFault::kTargetOutOfRange:
    case EcuFault::kWheelAngleOutOfRange: m.exit_reason = can::GuidanceExitReason::kOutOfRange; break;
    default: m.exit_reason = can::GuidanceExitReason::kFunctionFault; break;
  }
  m.remote_engage_switch_status = can::TwoBitStatus::kNotAvailable;
  if (!claim1_.CanSend(now)) return;
  if (ch1_->Send(can::Encode(m, claim1_.address()), now)) {
    ++status_.status_sent;
  } else {
    ++status_.tx_failures;
  }
}

void SteeringEcu::Tick(TimeNs now) {
  if (!started_) {  // the claim goes out before anything else
    started_ = true;
    // Ask every node for its claim (from the null address, as J1939-81 allows before one's
    // own claim): senders that claimed before we started are known at once.
    ch1_->Send(can::Encode(can::Request{can::kAddressClaimedPgn}, can::kNullAddress), now);
    claim1_.Start(now);
    claim2_.Start(now);
  }
  Drain();
  claim1_.Tick(now);
  claim2_.Tick(now);
  if (claim2_.state() == can::AddressClaimer::State::kCannotClaim && !block_sent_on_loss_ &&
      last_address2_ != can::kNullAddress) {
    // Lost channel 2's address: the last word there is "block", or the actuator would hold
    // the last set-point until its own timeout.
    block_sent_on_loss_ = true;
    status_.setpoint = 0;
    if (ch2_->Send(can::Encode(can::AuxValveCommandFromSetPoint(0, config_.valve_number), last_address2_), now)) {
      ++status_.commands_sent;
      sent_[sent_head_] = {now, 0};
      sent_head_ = (sent_head_ + 1) % sent_.size();
    } else {
      ++status_.tx_failures;
    }
  }
  if (now >= next_status_) {
    next_status_ = now + Schedule(MessageId::kGuidanceMachineStatus).period_ns;
    SendMachineStatus(now);
  }
  if (now >= next_control_) {
    Control(now);
    next_control_ = (next_control_ == 0 ? now : next_control_) + config_.control_period_ns;
    if (next_control_ <= now) next_control_ = now + config_.control_period_ns;
  }
  next_due_ = std::min({next_status_, next_control_, claim1_.NextDueNs(), claim2_.NextDueNs()});
}

}  // namespace ehsteer::ecu
