#include "can/decode.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "can/j1939.h"
#include "can/messages.h"
#include "common/units.h"

namespace ehsteer::can {
namespace {

/// What the identifier says a frame is, before its payload is looked at.
struct Identified {
  const MessageSpec* spec = nullptr;  ///< nullptr: unknown identifier
  int valve_number = -1;              ///< the valve PGNs only
};

const MessageSpec* SpecOf(std::uint32_t id_or_pgn, bool extended) {
  for (const MessageSpec& spec : kMessageSpecs) {
    if (spec.id_or_pgn == id_or_pgn && spec.extended == extended) return &spec;
  }
  return nullptr;
}

Identified Identify(const Frame& frame) {
  Identified r;
  if (!frame.extended) {
    r.spec = SpecOf(frame.id, false);
    return r;
  }
  const std::uint32_t pgn = PgnOf(frame.id & kExtendedIdMask);
  for (const std::uint32_t base : {kAuxValveCommandPgnBase, kAuxValveEstimatedFlowPgnBase}) {
    if (pgn >= base && pgn <= base + kMaxValveNumber) {
      r.spec = SpecOf(base, true);
      r.valve_number = static_cast<int>(pgn - base);
      return r;
    }
  }
  r.spec = SpecOf(pgn, true);
  return r;
}

std::optional<double> OptRadToDeg(const std::optional<double>& rad) {
  if (!rad) return std::nullopt;
  return RadToDeg(*rad);
}

/// Collects the fields of one message.
class FieldList {
 public:
  explicit FieldList(std::vector<DecodedField>& fields) : fields_(fields) {}

  /// A physical value; "n/a" when empty.
  void Value(std::string name, const std::optional<double>& value, int decimals, std::string unit,
             bool in_line = true) {
    DecodedField f;
    f.name = std::move(name);
    f.unit = value ? std::move(unit) : std::string();
    f.value = value ? fmt::format("{:.{}f}", *value, decimals) : std::string("n/a");
    f.number = value;
    f.in_line = in_line;
    fields_.push_back(std::move(f));
  }

  /// A state or code: `text` names it, `number` is its raw code (empty: no number).
  void State(std::string name, std::string text, std::optional<double> number,
             bool in_line = true) {
    DecodedField f;
    f.name = std::move(name);
    f.value = std::move(text);
    f.number = number;
    f.in_line = in_line;
    fields_.push_back(std::move(f));
  }

  /// A count or identifier printed as an integer.
  void Integer(std::string name, std::uint64_t raw, bool in_line = true) {
    State(std::move(name), std::to_string(raw), static_cast<double>(raw), in_line);
  }

 private:
  std::vector<DecodedField>& fields_;
};

std::string ValveStateText(ValveState s) {
  switch (s) {
    case ValveState::kBlock:
      return "block";
    case ValveState::kExtend:
      return "extend";
    case ValveState::kRetract:
      return "retract";
    case ValveState::kFloat:
      return "float";
    case ValveState::kDontCare:
      return "don't-care";
  }
  return fmt::format("state-{}", static_cast<unsigned>(s));
}

std::string FailSafeText(FailSafeMode m) {
  switch (m) {
    case FailSafeMode::kBlock:
      return "block";
    case FailSafeMode::kFloat:
      return "float";
  }
  return fmt::format("code-{}", static_cast<unsigned>(m));
}

std::string TwoBitText(TwoBitStatus s) {
  switch (s) {
    case TwoBitStatus::kNo:
      return "no";
    case TwoBitStatus::kYes:
      return "yes";
    case TwoBitStatus::kError:
      return "error";
    case TwoBitStatus::kNotAvailable:
      return "n/a";
  }
  return "n/a";
}

std::string HeadingReferenceText(HeadingReference r) {
  switch (r) {
    case HeadingReference::kTrue:
      return "true";
    case HeadingReference::kMagnetic:
      return "magnetic";
    case HeadingReference::kError:
      return "error";
    case HeadingReference::kNotAvailable:
      return "n/a";
  }
  return "n/a";
}

std::string CurvatureStatusText(CurvatureCommandStatus s) {
  switch (s) {
    case CurvatureCommandStatus::kNotIntendedForSteering:
      return "not-for-steering";
    case CurvatureCommandStatus::kIntendedForSteering:
      return "for-steering";
    case CurvatureCommandStatus::kError:
      return "error";
    case CurvatureCommandStatus::kNotAvailable:
      return "n/a";
  }
  return "n/a";
}

std::string LimitStatusText(GuidanceLimitStatus s) {
  switch (s) {
    case GuidanceLimitStatus::kNotLimited:
      return "not-limited";
    case GuidanceLimitStatus::kOperatorLimited:
      return "operator-limited";
    case GuidanceLimitStatus::kLimitedHigh:
      return "limited-high";
    case GuidanceLimitStatus::kLimitedLow:
      return "limited-low";
    case GuidanceLimitStatus::kNonRecoverableFault:
      return "non-recoverable-fault";
    case GuidanceLimitStatus::kNotAvailable:
      return "n/a";
  }
  return fmt::format("code-{}", static_cast<unsigned>(s));
}

std::string ExitReasonText(GuidanceExitReason r) {
  switch (r) {
    case GuidanceExitReason::kAllClear:
      return "all-clear";
    case GuidanceExitReason::kRemoteCommandTimeout:
      return "remote-command-timeout";
    case GuidanceExitReason::kOutOfRange:
      return "out-of-range";
    case GuidanceExitReason::kFunctionFault:
      return "function-fault";
    case GuidanceExitReason::kNotAvailable:
      return "n/a";
  }
  return fmt::format("code-{}", static_cast<unsigned>(r));
}

template <typename E>
unsigned Raw(E e) {
  return static_cast<unsigned>(e);
}

// Each Describe* decodes with the codec of messages.h and lists the fields; false + reason when
// the codec rejects the frame.
template <typename T>
bool Accepted(const DecodeResult<T>& r, FrameDescription& d) {
  if (!r.ok) d.reason = r.reason;
  return r.ok;
}

bool DescribeGnssPosition(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeGnssPositionRapidUpdate(frame);
  if (!Accepted(r, d)) return false;
  out.Value("lat", r.value.latitude_deg, 7, "deg");
  out.Value("lon", r.value.longitude_deg, 7, "deg");
  return true;
}

bool DescribeSpeed(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeSpeed(frame);
  if (!Accepted(r, d)) return false;
  out.Integer("sid", r.value.sid);
  out.Value("ground", r.value.ground_speed_m_s, 2, "m/s");
  out.Value("water", r.value.water_speed_m_s, 2, "m/s");
  out.Integer("water-ref", r.value.water_reference_type, r.value.water_reference_type != 0xFF);
  out.Integer("direction", r.value.speed_direction, r.value.speed_direction != 0x0F);
  return true;
}

bool DescribeVesselHeading(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeVesselHeading(frame);
  if (!Accepted(r, d)) return false;
  const auto& m = r.value;
  out.Integer("sid", m.sid);
  std::optional<double> heading_deg;
  if (m.yaw_rad) heading_deg = RadToDeg(HeadingFromYaw(*m.yaw_rad));
  out.Value("heading", heading_deg, 3, "deg");
  out.Value("yaw", OptRadToDeg(m.yaw_rad), 3, "deg");
  out.Value("deviation", OptRadToDeg(m.deviation_rad), 3, "deg");
  out.Value("variation", OptRadToDeg(m.variation_rad), 3, "deg");
  out.State("ref", HeadingReferenceText(m.reference), Raw(m.reference));
  return true;
}

bool DescribeAttitude(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeAttitude(frame);
  if (!Accepted(r, d)) return false;
  out.Integer("sid", r.value.sid);
  out.Value("yaw", OptRadToDeg(r.value.yaw_rad), 3, "deg");
  out.Value("pitch", OptRadToDeg(r.value.pitch_rad), 3, "deg");
  out.Value("roll", OptRadToDeg(r.value.roll_rad), 3, "deg");
  return true;
}

bool DescribeTargetAngle(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeTargetAngle(frame);
  if (!Accepted(r, d)) return false;
  out.State("", r.value.auto_steer_on ? "auto-steer on" : "auto-steer off",
            r.value.auto_steer_on ? kTargetAngleModeOn : kTargetAngleModeOff);
  out.Value("target", r.value.target_angle_deg, 2, "deg");
  return true;
}

bool DescribeSteeredWheelAngle(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeSteeredWheelAngle(frame);
  if (!Accepted(r, d)) return false;
  out.Value("angle", r.value.wheel_angle_deg, 2, "deg");
  return true;
}

bool DescribeGuidanceSystemCommand(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeGuidanceSystemCommand(frame);
  if (!Accepted(r, d)) return false;
  out.Value("curvature", r.value.curvature_per_km, 2, "1/km");
  out.State("status", CurvatureStatusText(r.value.status), Raw(r.value.status));
  return true;
}

bool DescribeGuidanceMachineStatus(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeGuidanceMachineStatus(frame);
  if (!Accepted(r, d)) return false;
  const auto& m = r.value;
  out.Value("curvature", m.estimated_curvature_per_km, 2, "1/km");
  out.State("lockout", TwoBitText(m.mechanical_system_lockout), Raw(m.mechanical_system_lockout));
  out.State("ready", TwoBitText(m.steering_system_readiness), Raw(m.steering_system_readiness));
  out.State("input-position", TwoBitText(m.steering_input_position_status),
            Raw(m.steering_input_position_status));
  out.State("reset-request", TwoBitText(m.request_reset_command_status),
            Raw(m.request_reset_command_status));
  out.State("limit", LimitStatusText(m.guidance_limit_status), Raw(m.guidance_limit_status));
  out.State("exit", ExitReasonText(m.exit_reason), Raw(m.exit_reason));
  out.State("remote-engage", TwoBitText(m.remote_engage_switch_status),
            Raw(m.remote_engage_switch_status));
  return true;
}

bool DescribeAuxValveCommand(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeAuxValveCommand(frame);
  if (!Accepted(r, d)) return false;
  const auto& m = r.value;
  out.Value("flow", m.port_flow_pct, 1, "%");
  out.State("", ValveStateText(m.state), Raw(m.state));
  out.State("fail-safe", FailSafeText(m.fail_safe_mode), Raw(m.fail_safe_mode));
  out.Integer("resolution-mode", m.resolution_mode, m.resolution_mode != 0);
  if (m.extended_port_flow_pct) {
    out.Value("extended-flow", m.extended_port_flow_pct, 4, "%");
  } else {
    out.State("extended-flow", "not-used", std::nullopt, false);
  }
  return true;
}

bool DescribeAuxValveEstimatedFlow(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeAuxValveEstimatedFlow(frame);
  if (!Accepted(r, d)) return false;
  const auto& m = r.value;
  out.Value("extend-flow", m.extend_flow_pct, 0, "%");
  out.Value("retract-flow", m.retract_flow_pct, 0, "%");
  out.State("", ValveStateText(m.state), Raw(m.state));
  out.State("fail-safe", FailSafeText(m.fail_safe_mode), Raw(m.fail_safe_mode));
  // Byte 4 is unverified (messages.h), so it is shown as the raw byte.
  out.State("limit", fmt::format("0x{:02X}", m.limit_status_raw), m.limit_status_raw);
  return true;
}

bool DescribeAddressClaimed(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeAddressClaimed(frame);
  if (!Accepted(r, d)) return false;
  const Name& n = r.value.name;
  // A 64-bit NAME does not fit a double exactly: it has text only.
  out.State("NAME", fmt::format("0x{:016X}", EncodeName(n)), std::nullopt);
  out.Integer("identity", n.identity_number);
  out.Integer("manufacturer", n.manufacturer_code);
  out.Integer("ecu-instance", n.ecu_instance);
  out.Integer("function-instance", n.function_instance);
  out.Integer("function", n.function);
  out.Integer("device-class", n.device_class);
  out.Integer("device-class-instance", n.device_class_instance);
  out.Integer("industry-group", n.industry_group);
  out.State("self-configurable", n.self_configurable_address ? "yes" : "no",
            n.self_configurable_address ? 1 : 0);
  out.State("reserved-bit", n.reserved ? "1" : "0", n.reserved ? 1 : 0, false);
  return true;
}

bool DescribeRequest(const Frame& frame, FrameDescription& d, FieldList& out) {
  const auto r = DecodeRequest(frame);
  if (!Accepted(r, d)) return false;
  const std::uint32_t pgn = r.value.requested_pgn;
  std::string text = std::to_string(pgn);
  if (const MessageSpec* spec = SpecOf(pgn, true)) text += fmt::format(" ({})", spec->name);
  out.State("requested PGN", text, pgn);
  return true;
}

using Describer = bool (*)(const Frame&, FrameDescription&, FieldList&);

Describer DescriberOf(const MessageSpec& spec) {
  if (!spec.extended) {
    return spec.id_or_pgn == kTargetAngleId ? DescribeTargetAngle : DescribeSteeredWheelAngle;
  }
  switch (spec.id_or_pgn) {
    case kGnssPositionPgn:
      return DescribeGnssPosition;
    case kSpeedPgn:
      return DescribeSpeed;
    case kVesselHeadingPgn:
      return DescribeVesselHeading;
    case kAttitudePgn:
      return DescribeAttitude;
    case kGuidanceSystemCommandPgn:
      return DescribeGuidanceSystemCommand;
    case kGuidanceMachineStatusPgn:
      return DescribeGuidanceMachineStatus;
    case kAuxValveCommandPgnBase:
      return DescribeAuxValveCommand;
    case kAuxValveEstimatedFlowPgnBase:
      return DescribeAuxValveEstimatedFlow;
    case kAddressClaimedPgn:
      return DescribeAddressClaimed;
    case kRequestPgn:
      return DescribeRequest;
    default:
      return nullptr;
  }
}

std::string FormatField(const DecodedField& f) {
  std::string s = f.name;
  if (!s.empty()) s += ' ';
  s += f.value;
  if (!f.unit.empty()) s += ' ' + f.unit;
  return s;
}

std::string RawText(const Frame& frame) {
  const std::string data = FormatData(frame);
  return data.empty() ? "raw (no data)" : "raw " + data;
}

}  // namespace

std::string FormatAddress(std::uint8_t address) {
  if (address == kGlobalAddress) return "global";
  if (address == kNullAddress) return "null";
  return fmt::format("0x{:02X}", address);
}

std::string FormatData(const Frame& frame) {
  std::string s;
  const int bytes = frame.dlc > 8 ? 8 : frame.dlc;
  for (int i = 0; i < bytes; ++i) {
    if (i > 0) s += ' ';
    s += fmt::format("{:02X}", frame.data[static_cast<std::size_t>(i)]);
  }
  return s;
}

FrameDescription DecodeFrame(const Frame& frame) {
  FrameDescription d;
  d.frame = frame;
  if (frame.extended) {
    const std::uint32_t id = frame.id & kExtendedIdMask;
    d.pgn = PgnOf(id);
    d.priority = PriorityOf(id);
    d.source = SourceOf(id);
    d.destination = DestinationOf(id);
  }
  const Identified what = Identify(frame);
  if (what.spec == nullptr) return d;
  d.name = what.spec->name;
  if (what.valve_number >= 0) d.name += fmt::format(" valve {}", what.valve_number);
  const Describer describe = DescriberOf(*what.spec);
  if (describe == nullptr) return d;  // a spec without a describer: shown as unknown, raw
  FieldList fields(d.fields);
  if (describe(frame, d, fields)) {
    d.kind = FrameKind::kDecoded;
  } else {
    d.kind = FrameKind::kMalformed;
    d.fields.clear();
  }
  return d;
}

std::string FormatDescription(const FrameDescription& d) {
  std::string s = d.name;
  if (d.kind == FrameKind::kUnknown) {
    if (d.pgn) {
      s += fmt::format("  PGN {} (0x{:05X}) prio {}", *d.pgn, *d.pgn, *d.priority);
    } else {
      s += fmt::format("  11-bit id 0x{:03X}", d.frame.id);
    }
  }
  if (d.source && d.destination) {
    s += fmt::format("  {} -> {}", FormatAddress(*d.source), FormatAddress(*d.destination));
  }
  switch (d.kind) {
    case FrameKind::kDecoded: {
      std::string fields;
      for (const DecodedField& f : d.fields) {
        if (!f.in_line) continue;
        if (!fields.empty()) fields += ' ';
        fields += FormatField(f);
      }
      if (!fields.empty()) s += "  " + fields;
      break;
    }
    case FrameKind::kMalformed:
      s += fmt::format("  malformed: {}  {}", d.reason, RawText(d.frame));
      break;
    case FrameKind::kUnknown:
      s += "  " + RawText(d.frame);
      break;
  }
  return s;
}

std::string DescribeFrame(const Frame& frame) { return FormatDescription(DecodeFrame(frame)); }

}  // namespace ehsteer::can
