#include "ecu/eps_node.h"

#include "can/messages.h"
#include "common/error.h"

namespace ehsteer::ecu {

void EpsNodeConfig::Validate() const {
  controller.Validate();
  RequireInRange("eps.control_period_s", ToSeconds(control_period_ns), 1e-4, 0.1);
  RequireInRange("eps.latency_s", ToSeconds(latency_ns), 0.0, 1.0);
  RequireInRange("eps.target_timeout_s", ToSeconds(target_timeout_ns), 0.01, 10.0);
}

EpsNode::EpsNode(const EpsNodeConfig& config, can::CanPort& channel1)
    : config_(config), ch1_(&channel1), controller_(config.controller) {
  config_.Validate();
}

double EpsNode::Tick(TimeNs now, double encoder_column_deg) {
  can::Frame f;
  TimeNs ts = 0;
  const int capacity = static_cast<int>(pending_.size());
  while (ch1_->Receive(f, ts)) {
    if (f.extended || f.id != can::kTargetAngleId) continue;
    const auto d = can::DecodeTargetAngle(f);
    if (!d) {
      ++malformed_;
      continue;
    }
    if (count_ == capacity) {  // latency longer than the buffer: drop the oldest
      head_ = (head_ + 1) % capacity;
      --count_;
    }
    pending_[(head_ + count_) % capacity] = {ts + config_.latency_ns, d.value.target_angle_deg,
                                             d.value.auto_steer_on};
    ++count_;
  }
  while (count_ > 0 && pending_[head_].due <= now) {
    target_deg_ = pending_[head_].target_deg;
    on_ = pending_[head_].on;
    have_target_ = true;
    target_time_ = pending_[head_].due;
    head_ = (head_ + 1) % capacity;
    --count_;
  }
  if (now < next_control_) return torque_;
  const double dt = last_control_ < 0 ? ToSeconds(config_.control_period_ns)
                                      : ToSeconds(now - last_control_);
  last_control_ = now;
  next_control_ = now + config_.control_period_ns;
  engaged_ = have_target_ && on_ && now - target_time_ <= config_.target_timeout_ns;
  control::EpsControllerInputs in;
  in.target_wheel_deg = target_deg_;
  in.encoder_column_deg = encoder_column_deg;
  in.engaged = engaged_;
  last_ = controller_.Step(in, dt);
  torque_ = last_.motor_torque_nm;
  return torque_;
}

}  // namespace ehsteer::ecu
