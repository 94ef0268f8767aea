// The steering ECU node: wires the pure SteeringController to CAN frames, timeouts and a
// lifecycle (SYSTEM.md 6-7). It sees the world only through frames:
//   rx channel 1: Target Angle 0x600 (mode on/off + target steered angle)
//   rx channel 1: Guidance System Command PGN 44288 to our address (steer-ready interface, as a
//                 Danfoss PVED-CL: curvature + "intended for steering"; the thesis's VT also
//                 sends it, 3 bytes, as its auto-steer switch)
//   rx channel 2: Primary Steered Wheel Angle 0x105
//   tx channel 2: Auxiliary Valve Command PGN 65072 + valve number, every control period
//   tx channel 1: Guidance Machine Status PGN 44032, every 100 ms
// Command source (configurable): Target Angle, or Guidance System Command, whose curvature
// becomes a steered angle through the bicycle model, delta = atan(L * kappa).
// Lifecycle: kStandby (auto-steer off or never engaged) -> kActive (engaged, inputs fresh)
//   -> kFault (an input went stale, out of range or non-finite; a latched reason) -> kStandby
//   again when the operator switches auto-steer off.
// Network management: the ECU claims its address on both channels (ISO 11783-5) before it sends
// anything else, and waits the 250 ms contention time; losing the address on a channel (a lower
// NAME claims it and ours is not self-configurable) stops all sending there: the valve
// actuator then blocks on its own command timeout.
// Safety: in every state but kActive the valve command is "block, 0 %". Tick never throws.
#pragma once

#include <cstdint>

#include "can/address_claim.h"
#include "can/messages.h"
#include "common/time.h"
#include "control/steering_controller.h"
#include "can/can_port.h"
#include "ecu/network.h"

namespace ehsteer::ecu {

enum class CommandSource {
  kTargetAngle,  ///< Target Angle 0x600 drives; a VT's Guidance System Command is an on/off switch
  kGuidance,     ///< Guidance System Command curvature drives (steer-ready valve behaviour)
};
const char* ToString(CommandSource s);

struct SteeringEcuConfig {
  control::SteeringControllerParams controller;
  CommandSource command_source = CommandSource::kTargetAngle;
  double wheelbase_m = 2.2;           ///< curvature <-> steered angle (test tractor, project choice)
  double max_steer_angle_deg = 30.0;  ///< the cylinder's end stops (docs/plant.md geometry)
  TimeNs guidance_timeout_ns = 150 * kNsPerMs;  ///< Guidance System Command stale after
  std::uint8_t address = kSteeringEcuAddress;
  std::uint8_t valve_number = 0;
  TimeNs control_period_ns = Schedule(MessageId::kAuxValveCommand).period_ns;
  TimeNs target_timeout_ns = 300 * kNsPerMs;
  TimeNs wheel_angle_timeout_ns = 50 * kNsPerMs;
  double max_wheel_angle_deg = 45.0;  ///< beyond this a reading is a sensor fault
  bool extend_is_left = true;         ///< plumbing: the extend port steers left
  /// ISO 11783-5 NAME (project values: identity 0x19, function 0x82 = steering control is a
  /// project choice; industry group 2, agricultural). Not self-configurable: the thesis's
  /// network uses fixed addresses (CAN-DATABASE.md).
  can::Name name{.identity_number = 0x19, .manufacturer_code = can::kEhsteerManufacturerCode, .function = 0x82,
                 .device_class = 1, .self_configurable_address = false};

  void Validate() const;
};

enum class EcuState { kStandby, kActive, kFault };
enum class EcuFault {
  kNone,
  kTargetTimeout,
  kWheelAngleTimeout,
  kWheelAngleOutOfRange,
  kWheelAngleNotAvailable,
  kNonFiniteInput,
  kGuidanceTimeout,
  kAddressLost,
};
const char* ToString(EcuState s);
const char* ToString(EcuFault f);

struct SteeringEcuStatus {
  EcuState state = EcuState::kStandby;
  EcuFault fault = EcuFault::kNone;
  double target_deg = 0.0;
  double measured_deg = 0.0;
  int setpoint = 0;  ///< last signed set-point sent (-250..250)
  control::SteeringControllerOutputs controller;
  std::uint64_t malformed_frames = 0;
  std::uint64_t tx_failures = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t status_sent = 0;
  bool limited = false;  ///< the wanted angle was beyond max_steer_angle_deg
};

class SteeringEcu {
 public:
  SteeringEcu(const SteeringEcuConfig& config, can::CanPort& channel1, can::CanPort& channel2);
  /// Call at least every control period; runs the control step when one is due.
  void Tick(TimeNs now);
  const SteeringEcuStatus& status() const { return status_; }
  const SteeringEcuConfig& config() const { return config_; }

 private:
  void Drain();
  void Control(TimeNs now);
  void SendMachineStatus(TimeNs now);
  bool Claimed(TimeNs now) const;
  EcuFault CheckInputs(TimeNs now) const;
  bool Engaged() const;

  SteeringEcuConfig config_;
  can::CanPort* ch1_;
  can::CanPort* ch2_;
  can::AddressClaimer claim1_;
  can::AddressClaimer claim2_;
  bool started_ = false;
  control::SteeringController controller_;
  SteeringEcuStatus status_;
  TimeNs next_control_ = 0;
  TimeNs last_control_ = -1;
  bool auto_steer_on_ = false;
  bool have_target_ = false;
  TimeNs target_time_ = 0;
  double target_rate_deg_s_ = 0.0;  ///< from consecutive target frames and their timestamps
  bool have_angle_ = false;
  TimeNs angle_time_ = 0;
  bool angle_available_ = true;
  // Guidance System Command (steer-ready interface / VT switch)
  bool have_guidance_ = false;
  TimeNs guidance_time_ = 0;
  bool guidance_intended_ = false;
  double guidance_angle_deg_ = 0.0;
  bool vt_switch_seen_ = false;
  TimeNs next_status_ = 0;
};

}  // namespace ehsteer::ecu
