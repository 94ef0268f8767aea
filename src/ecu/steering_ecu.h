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
//   rx channel 1: the VT's auto-steer switch: Guidance System Command from the VT's address
//                 (vt_address, 0x38), the thesis's 3-byte frame 0x0CAD1938, 00 00 01 on /
//                 00 00 00 off, repeated every 100 ms (docs/can.md "VT switch")
// Lifecycle: kStandby (auto-steer off or never engaged) -> kActive (engaged, inputs fresh)
//   -> kFault (an input went stale, out of range or non-finite; a latched reason) -> kStandby
//   again when the operator switches auto-steer off (a fresh "off" from the source or the VT);
//   a following "on" engages again. A source that keeps sending "on" keeps the fault.
// Block deadlines: every timeout is the time from the last good frame to the valve being
//   blocked. The ECU checks inputs once per control period and its block frame still has to
//   cross the bus, so it faults when an input is older than
//     timeout - control_period - kBlockAllowanceNs
//   (the check lands at most one period later; the frame and the actuator's poll take the rest).
// Senders: Guidance System Command and the VT switch count only from a source address that
//   holds an address claim seen on channel 1 (and whose NAME is in accept_names, if given);
//   Target Angle 0x600 has no source address: it counts only while target_source_address
//   (0x1C) is claimed (and its NAME accepted). Anything else is dropped and counted
//   (rejected_frames). The ECU asks for every claim (Request for 60928) when it starts.
// Plausibility: while active, the wheel must follow the valve. The motion the set-point should
//   give (inverse valve transform, rate = ln(|sp| / a) / b) is integrated; whenever it reaches
//   plausibility_motion_deg, the measured angle must have moved at least
//   plausibility_fraction of it in the same direction: a frozen or wrong-sign sensor faults.
//   The set-point is taken controller.tau_dt_s late (the valve's dead time); no check while the
//   wheel is within 1 deg of max_steer_angle_deg and pushed outwards (its end stop).
// Network management: the ECU claims its address on both channels (ISO 11783-5) before it sends
// anything else, and waits the 250 ms contention time; losing the address on channel 2 (a lower
// NAME claims it and ours is not self-configurable) sends one last "block" command from the
// lost address, then nothing more there (the actuator would otherwise hold the last set-point
// until its own timeout); losing it on channel 1 faults and blocks through channel 2.
// Safety: in every state but kActive the valve command is "block, 0 %". Tick never throws.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "can/address_claim.h"
#include "can/j1939.h"
#include "can/messages.h"
#include "common/time.h"
#include "control/steering_law.h"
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
  TimeNs guidance_timeout_ns = 150 * kNsPerMs;  ///< valve blocked this long after the last command
  std::uint8_t address = kSteeringEcuAddress;
  std::uint8_t valve_number = 0;
  TimeNs control_period_ns = Schedule(MessageId::kAuxValveCommand).period_ns;
  TimeNs target_timeout_ns = 300 * kNsPerMs;      ///< block deadline after the last Target Angle
  TimeNs wheel_angle_timeout_ns = 50 * kNsPerMs;  ///< block deadline after the last wheel angle
  /// The VT switch must be repeated at least this often once it has been heard; missing for
  /// longer while active: fault "VT switch timed out" (valve blocked within it).
  TimeNs vt_timeout_ns = 300 * kNsPerMs;
  std::uint8_t vt_address = kVtAddress;
  /// Target Angle has no source address: it is accepted while this address is claimed.
  std::uint8_t target_source_address = kPathTrackerAddress;
  /// NAMEs (ISO 11783-5, 64-bit) allowed to command; empty: any claimed NAME.
  std::vector<std::uint64_t> accept_names;
  /// Predicted motion per check; 0 = check off, the default: on the corrected twin (open-centre
  /// PVP, no low-pass) the check false-trips in normal driving on the field paths (Test 1, Test 2
  /// EHPV at 3-4 deg), so it is opt-in until it is made robust (docs/faults.md).
  double plausibility_motion_deg = 0.0;
  /// Share of it the wheel must have moved: the transform is the 19.3 L/min fit, at 12 L/min in
  /// the field the wheel moves a quarter of it (docs/faults.md); frozen moves 0, wrong sign < 0.
  double plausibility_fraction = 0.05;
  /// The valve's transport delay (command to first wheel motion) the check allows for: the
  /// thesis's EHPV step moved after about 0.2 s (SYSTEM.md 5). Its own value, not
  /// controller.tau_dt_s: that is the loop's delay behind the target (with the loop's own lag),
  /// a feedforward setting a safety check must not depend on.
  double plausibility_delay_s = 0.2;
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
  kTargetOutOfRange,
  kVtTimeout,
  kWheelAngleFrozen,
  kWheelAngleWrongDirection,
};

/// Time the ECU's block frame needs after the check that decides it: the frame's wait for
/// the bus and its transmission (<= 1.3 ms on 250 kbit/s behind one 8-byte frame) and the
/// actuator's 1 ms poll, with margin for a real-time process's wake-up jitter.
inline constexpr TimeNs kBlockAllowanceNs = 5 * kNsPerMs;

/// Address claims seen on one channel: which NAME holds which address (ISO 11783-5: the lower
/// NAME wins a contended address; a Cannot Claim, from 0xFE, frees the NAME's address).
class ClaimTable {
 public:
  void OnFrame(const can::Frame& frame);
  bool Claimed(std::uint8_t address) const { return held_[address]; }
  std::uint64_t NameAt(std::uint8_t address) const { return name_[address]; }

 private:
  std::array<bool, 256> held_{};
  std::array<std::uint64_t, 256> name_{};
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
  std::uint64_t rejected_frames = 0;  ///< commands from a sender without an (accepted) claim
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
  bool Engaged(TimeNs now) const;
  bool Accepted(std::uint8_t source) const;
  bool Stale(TimeNs now, TimeNs last, TimeNs timeout) const;
  EcuFault CheckPlausibility(double dt_s, int setpoint);

  SteeringEcuConfig config_;
  can::CanPort* ch1_;
  can::CanPort* ch2_;
  can::AddressClaimer claim1_;
  can::AddressClaimer claim2_;
  bool started_ = false;
  control::SteeringLaw controller_;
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
  bool vt_on_ = false;
  TimeNs vt_time_ = 0;
  ClaimTable claims1_;
  bool block_sent_on_loss_ = false;
  std::uint8_t last_address2_ = can::kNullAddress;
  // Plausibility window: predicted motion since its start, measured angle at its start.
  double predicted_deg_ = 0.0;
  double window_start_deg_ = 0.0;
  bool window_open_ = false;
  bool early_checked_ = false;
  std::array<int, 64> sp_history_{};  ///< set-points of past control steps (the valve's dead time)
  std::size_t sp_head_ = 0;
  TimeNs next_status_ = 0;
};

}  // namespace ehsteer::ecu
