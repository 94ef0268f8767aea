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
  // Auxiliary Valve Commands must be at least 10 ms apart (CAN-DATABASE.md 9).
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
  RequireInRange("ecu.plausibility_motion_deg", plausibility_motion_deg, 0.0, 90.0);
  RequireInRange("ecu.plausibility_fraction", plausibility_fraction, 0.0, 1.0);
  RequireInRange("ecu.plausibility_delay_s", plausibility_delay_s, 0.0, 1.0);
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

EcuFault SteeringEcu::CheckPlausibility(double dt_s, int setpoint) {
  if (config_.plausibility_motion_deg <= 0.0) return EcuFault::kNone;
  const auto& k = config_.controller;
  // The wheel answers a set-point only after the valve's transport delay (plausibility_delay_s):
  // compare it with the set-point of that long ago, from a ring of past control steps.
  sp_history_[sp_head_] = setpoint;
  sp_head_ = (sp_head_ + 1) % sp_history_.size();
  const int lag = std::clamp(static_cast<int>(std::lround(config_.plausibility_delay_s / ToSeconds(config_.control_period_ns))), 0,
                             static_cast<int>(sp_history_.size()) - 1);
  const int delayed = sp_history_[(sp_head_ + sp_history_.size() - 1 - static_cast<std::size_t>(lag)) % sp_history_.size()];
  // The rate the valve should give (the inverse valve transform read forwards), + = left.
  const int left = config_.extend_is_left ? delayed : -delayed;
  const double mag = std::abs(left);
  const double rate = mag > k.transform_a ? std::log(mag / k.transform_a) / k.transform_b_per_deg_s : 0.0;
  const double step = (left > 0 ? rate : -rate) * dt_s;
  // Against its end stop the wheel cannot follow: no check there.
  const bool at_stop = std::fabs(status_.measured_deg) >= config_.max_steer_angle_deg - kEndStopMarginDeg &&
                       (step > 0) == (status_.measured_deg > 0);
  if (!window_open_ || at_stop || (step != 0.0 && predicted_deg_ != 0.0 && (step > 0) != (predicted_deg_ > 0))) {
    window_open_ = true;  // a new window at every reversal of the command
    early_checked_ = false;
    predicted_deg_ = 0.0;
    window_start_deg_ = status_.measured_deg;
  }
  predicted_deg_ += step;
  // A wheel that runs the wrong way does not need the whole window to show it: at a third of
  // it, motion against the command by 3/4 of the prediction is already a fault (the thesis
  // scenarios show at most 0.38 of it, path Test 1; docs/faults.md).
  if (std::fabs(predicted_deg_) >= config_.plausibility_motion_deg / 3.0 && !early_checked_) {
    early_checked_ = true;
    const double against = (window_start_deg_ - status_.measured_deg) * (predicted_deg_ > 0 ? 1.0 : -1.0);
    if (against >= 0.75 * std::fabs(predicted_deg_)) {
      window_open_ = false;
      return EcuFault::kWheelAngleWrongDirection;
    }
  }
  if (std::fabs(predicted_deg_) < config_.plausibility_motion_deg) return EcuFault::kNone;
  const double moved = (status_.measured_deg - window_start_deg_) * (predicted_deg_ > 0 ? 1.0 : -1.0);
  const double wanted = std::fabs(predicted_deg_);
  window_open_ = false;
  if (moved >= config_.plausibility_fraction * wanted) return EcuFault::kNone;
  return moved <= -config_.plausibility_fraction * wanted ? EcuFault::kWheelAngleWrongDirection
                                                          : EcuFault::kWheelAngleFrozen;
}

void SteeringEcu::Control(TimeNs now) {
  const double dt = last_control_ < 0 ? ToSeconds(config_.control_period_ns)
                                      : ToSeconds(now - last_control_);
  last_control_ = now;
  EcuFault fault = CheckInputs(now);
  // The set-point the valve had during the last period against what the wheel did meanwhile.
  if (fault == EcuFault::kNone && status_.state == EcuState::kActive) {
    fault = CheckPlausibility(dt, status_.setpoint);
  } else if (status_.state != EcuState::kActive) {
    window_open_ = false;
    sp_history_.fill(0);
  }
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
}

}  // namespace ehsteer::ecu
