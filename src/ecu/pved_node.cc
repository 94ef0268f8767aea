#include "ecu/pved_node.h"

#include <algorithm>

#include "can/j1939.h"
#include "can/messages.h"
#include "common/error.h"

namespace ehsteer::ecu {

void PvedNodeConfig::Validate() const {
  if (valve_number > can::kMaxValveNumber) {
    ThrowConfigError("pved.valve_number", fmt::format("{}", valve_number), "must be 0..15");
  }
  RequireInRange("pved.command_timeout_s", ToSeconds(command_timeout_ns), 0.01, 10.0);
  if (poll_period_ns <= 0 || poll_period_ns >= command_timeout_ns) {
    ThrowConfigError("pved.poll_period", fmt::format("{} ns", poll_period_ns), "must be in (0, command timeout)");
  }
}

PvedNode::PvedNode(const PvedNodeConfig& config, can::CanPort& channel2)
    : config_(config),
      ch2_(&channel2),
      claim_(config.name, static_cast<std::uint8_t>(config.address + config.valve_number), channel2) {
  config_.Validate();
}

TimeNs PvedNode::NextDueAfterTick() const {
  // The first poll that sees the command too old: now - command_time + poll > timeout.
  const TimeNs timeout = have_command_ && !timed_out_
                             ? command_time_ + config_.command_timeout_ns - config_.poll_period_ns + 1
                             : can::AddressClaimer::kNeverNs;
  const TimeNs status = std::max(next_status_, claim_.SendableFromNs());
  return std::min({timeout, status, claim_.NextDueNs()});
}

void PvedNode::Tick(TimeNs now) {
  can::Frame f;
  TimeNs ts = 0;
  const std::uint32_t pgn = can::kAuxValveCommandPgnBase + config_.valve_number;
  if (!started_) {
    started_ = true;
    claim_.Start(now);
  }
  while (ch2_->Receive(f, ts)) {
    claim_.OnFrame(f, ts);
    if (!f.extended || can::PgnOf(f.id) != pgn) continue;
    const auto d = can::DecodeAuxValveCommand(f);
    if (!d) {
      ++malformed_;
      continue;
    }
    setpoint_ = can::SetPointOf(d.value);
    blocked_ = d.value.state == can::ValveState::kBlock || setpoint_ == 0;
    have_command_ = true;
    command_time_ = ts;
  }
  timed_out_ = !have_command_ || now - command_time_ + config_.poll_period_ns > config_.command_timeout_ns;
  if (timed_out_) {
    blocked_ = true;
    setpoint_ = 0;
  }
  claim_.Tick(now);
  if (now >= next_status_ && claim_.CanSend(now)) {
    next_status_ = now + Schedule(MessageId::kAuxValveEstimatedFlow).period_ns;
    can::AuxValveEstimatedFlow msg;
    msg.valve_number = config_.valve_number;
    msg.extend_flow_pct = extend_pct_;
    msg.retract_flow_pct = retract_pct_;
    msg.state = blocked_ ? can::ValveState::kBlock
                         : (setpoint_ > 0 ? can::ValveState::kExtend : can::ValveState::kRetract);
    ch2_->Send(can::Encode(msg, claim_.address()), now);
  }
  next_due_ = NextDueAfterTick();
}

}  // namespace ehsteer::ecu
