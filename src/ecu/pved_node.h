// The EHPV's digital actuator (PVED-CC) as a network node on channel 2.
//   rx: Auxiliary Valve Command PGN 65072 + valve number -> spool command (set-point / 250)
//   tx: Auxiliary Valve Estimated Flow PGN 65040 + valve number, every 100 ms
// No command for the timeout (300 ms default, docs/can-database.md 9) blocks the valve on the
// actuator's own authority, whatever the ECU does: the node polls every poll_period and blocks
// at the last poll before the deadline, so the valve is blocked within the timeout of the last
// command, never a poll later. Like every ISOBUS node it claims its address
// (0x80 + valve number) before it sends its status.
#pragma once

#include <cstdint>

#include "can/address_claim.h"
#include "can/can_port.h"
#include "common/time.h"
#include "ecu/network.h"

namespace ehsteer::ecu {

struct PvedNodeConfig {
  std::uint8_t valve_number = 0;
  std::uint8_t address = kEhpvAddress;
  /// NAME of the simulated actuator (project values; a real PVED-CC brings its own).
  can::Name name{.identity_number = 0x80, .manufacturer_code = can::kEhsteerManufacturerCode, .function = 0x81,
                 .device_class = 1, .self_configurable_address = false};
  TimeNs command_timeout_ns = 300 * kNsPerMs;
  TimeNs poll_period_ns = 1 * kNsPerMs;  ///< how often Tick is called (the actuator's loop)
  void Validate() const;
};

class PvedNode {
 public:
  PvedNode(const PvedNodeConfig& config, can::CanPort& channel2);
  void Tick(TimeNs now);
  /// Earliest time Tick has work of its own (start, the command timeout's poll, Estimated Flow,
  /// the address claim's timers). A Tick before it with no frame waiting changes nothing, so a
  /// caller may skip it (sim::HilRig does). Computed at the end of each Tick.
  TimeNs NextDueNs() const { return next_due_; }
  /// Spool command in [-1, 1] for the plant (0 when blocked).
  double spool_command() const { return blocked_ ? 0.0 : setpoint_ / 250.0; }
  bool blocked() const { return blocked_; }
  bool timed_out() const { return timed_out_; }
  /// The plant reports the metered flow for the Estimated Flow message [% of the pump flow].
  void SetEstimatedFlowPct(double extend_pct, double retract_pct) {
    extend_pct_ = extend_pct;
    retract_pct_ = retract_pct;
  }
  std::uint64_t malformed_frames() const { return malformed_; }
  /// Delivery time of the last valve command received; -1 before the first.
  TimeNs last_command_ns() const { return have_command_ ? command_time_ : -1; }

 private:
  TimeNs NextDueAfterTick() const;

  PvedNodeConfig config_;
  can::CanPort* ch2_;
  can::AddressClaimer claim_;
  bool started_ = false;
  int setpoint_ = 0;
  bool blocked_ = true;
  bool timed_out_ = false;
  bool have_command_ = false;
  TimeNs command_time_ = 0;
  TimeNs next_status_ = 0;
  double extend_pct_ = 0.0;
  double retract_pct_ = 0.0;
  std::uint64_t malformed_ = 0;
  TimeNs next_due_ = 0;  ///< NextDueNs: 0 until the first Tick
};

}  // namespace ehsteer::ecu
