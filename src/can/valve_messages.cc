#include "can/valve_messages.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "can/message_codec.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::can {

using namespace codec;

Frame Encode(const AuxValveCommand& msg, std::uint8_t source, std::uint8_t priority) {
  EHSTEER_CHECK(msg.valve_number <= kMaxValveNumber);
  Frame f =
      MakeExtended(priority, kAuxValveCommandPgnBase + msg.valve_number, source, kGlobalAddress, 8);
  f.data[0] = static_cast<std::uint8_t>(
      ToRaw(msg.port_flow_pct, kPortFlowResolutionPct, 0.0, 0, kPortFlowRawMax, 0));
  f.data[1] = static_cast<std::uint8_t>(0xFC | FitBits(msg.resolution_mode, 2));
  f.data[2] = static_cast<std::uint8_t>(FitBits(Raw(msg.state), 4) | 0x30 |
                                        FitBits(Raw(msg.fail_safe_mode), 2) << 6);
  PutU16(f, 3,
         OptionalToRaw(msg.extended_port_flow_pct, kExtendedPortFlowResolutionPct, 0.0, 0,
                       kExtendedPortFlowRawMax, kJ1939U16Na));
  return f;
}

DecodeResult<AuxValveCommand> DecodeAuxValveCommand(const Frame& frame) {
  if (const char* why = CheckExtendedRange(frame, kAuxValveCommandPgnBase, kMaxValveNumber + 1,
                                           kAuxValveCommandMinDlc)) {
    return Reject<AuxValveCommand>(why);
  }
  if (frame.data[0] > kPortFlowRawMax) {
    return Reject<AuxValveCommand>("port flow command above 250 (100 %)");
  }
  const std::uint16_t extended_raw = GetU16(frame, 3);
  if (extended_raw > kExtendedPortFlowRawMax && extended_raw <= kJ1939U16Max) {
    return Reject<AuxValveCommand>("extended port flow above 64000 (100 %)");
  }
  AuxValveCommand msg;
  msg.valve_number = static_cast<std::uint8_t>(PgnOf(frame.id) - kAuxValveCommandPgnBase);
  msg.port_flow_pct = FromRaw(frame.data[0], kPortFlowResolutionPct, 0.0);
  msg.resolution_mode = static_cast<std::uint8_t>(frame.data[1] & 0x03);
  msg.state = static_cast<ValveState>(frame.data[2] & 0x0F);
  msg.fail_safe_mode = static_cast<FailSafeMode>((frame.data[2] >> 6) & 0x03);
  msg.extended_port_flow_pct =
      OptionalFromRaw(extended_raw, kJ1939U16Max, kExtendedPortFlowResolutionPct, 0.0);
  return Accept(msg);
}

AuxValveCommand AuxValveCommandFromSetPoint(int set_point, std::uint8_t valve_number,
                                            FailSafeMode fail_safe) {
  const int clamped = std::clamp(set_point, -kValveSetPointMax, kValveSetPointMax);
  AuxValveCommand cmd;
  cmd.valve_number = valve_number;
  cmd.fail_safe_mode = fail_safe;
  cmd.state =
      clamped > 0 ? ValveState::kExtend : (clamped < 0 ? ValveState::kRetract : ValveState::kBlock);
  cmd.port_flow_pct =
      static_cast<double>(clamped < 0 ? -clamped : clamped) * kPortFlowResolutionPct;
  return cmd;
}

int SetPointOf(const AuxValveCommand& command) {
  const auto counts = static_cast<int>(
      ToRaw(command.port_flow_pct, kPortFlowResolutionPct, 0.0, 0, kPortFlowRawMax, 0));
  switch (command.state) {
    case ValveState::kExtend:
      return counts;
    case ValveState::kRetract:
      return -counts;
    default:
      return 0;
  }
}

Frame Encode(const AuxValveEstimatedFlow& msg, std::uint8_t source, std::uint8_t priority) {
  EHSTEER_CHECK(msg.valve_number <= kMaxValveNumber);
  Frame f = MakeExtended(priority, kAuxValveEstimatedFlowPgnBase + msg.valve_number, source,
                         kGlobalAddress, 8);
  f.data[0] =
      static_cast<std::uint8_t>(OptionalToRaw(msg.extend_flow_pct, kEstimatedFlowResolutionPct,
                                              kEstimatedFlowOffsetPct, 0, 250, kJ1939U8Na));
  f.data[1] =
      static_cast<std::uint8_t>(OptionalToRaw(msg.retract_flow_pct, kEstimatedFlowResolutionPct,
                                              kEstimatedFlowOffsetPct, 0, 250, kJ1939U8Na));
  f.data[2] = static_cast<std::uint8_t>(FitBits(Raw(msg.state), 4) | 0x30 |
                                        FitBits(Raw(msg.fail_safe_mode), 2) << 6);
  f.data[3] = msg.limit_status_raw;
  return f;
}

DecodeResult<AuxValveEstimatedFlow> DecodeAuxValveEstimatedFlow(const Frame& frame) {
  if (const char* why = CheckExtendedRange(frame, kAuxValveEstimatedFlowPgnBase,
                                           kMaxValveNumber + 1, kAuxValveEstimatedFlowMinDlc)) {
    return Reject<AuxValveEstimatedFlow>(why);
  }
  AuxValveEstimatedFlow msg;
  msg.valve_number = static_cast<std::uint8_t>(PgnOf(frame.id) - kAuxValveEstimatedFlowPgnBase);
  msg.extend_flow_pct =
      OptionalFromRaw(frame.data[0], 250, kEstimatedFlowResolutionPct, kEstimatedFlowOffsetPct);
  msg.retract_flow_pct =
      OptionalFromRaw(frame.data[1], 250, kEstimatedFlowResolutionPct, kEstimatedFlowOffsetPct);
  msg.state = static_cast<ValveState>(frame.data[2] & 0x0F);
  msg.fail_safe_mode = static_cast<FailSafeMode>((frame.data[2] >> 6) & 0x03);
  msg.limit_status_raw = frame.data[3];
  return Accept(msg);
}

}  // namespace ehsteer::can
