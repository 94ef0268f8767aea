#include "experiments/faults.h"

#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "can/address_claim.h"
#include "can/j1939.h"
#include "can/messages.h"
#include "can/virtual_bus.h"
#include "common/error.h"
#include "common/units.h"
#include "experiments/scenario.h"
#include "sim/fault_injection.h"
#include "sim/hil_simulation.h"

namespace ehsteer::experiments {

namespace {

using sim::NodeRole;
using sim::PortFault;
using sim::PortFaultSpec;
using sim::TxEdit;

constexpr TimeNs kOnsetNs = 1500 * kNsPerMs;     // the sine's zero crossing: the wheel is moving
constexpr TimeNs kWindowNs = 600 * kNsPerMs;     // watched after the onset
constexpr TimeNs kNodeTickNs = kNsPerMs;
constexpr TimeNs kReengageAfterNs = 600 * kNsPerMs;  // recovery case: operator's off -> on
constexpr TimeNs kRecoveryWindowNs = 1200 * kNsPerMs;

// The rig of every case: the HIL sine, fast (0.5 Hz) so the valve is open at the onset; the
// dead time given (no identification run). `ehsteer faults --rig sine|field` prints these two
// for the process tests (tools/faults-udp.sh, src/apps/test/field_process_test.sh).
constexpr const char* kSineScenario = R"(
name = "faults"
system = "ehpv"
pump_flow_lpm = 19.3
[target]
kind = "sine"
amplitude_deg = 5.0
frequency_hz = 0.5
start_s = 0.5
[load]
kind = "hil"
[controller]
tau_dt_s = 0.15
)";

// A field run (path Test 2, 5.5 km/h) for the GNSS faults: the tracker steers from the bus.
constexpr const char* kFieldScenario = R"(
name = "faults-field"
system = "ehpv"
pump_flow_lpm = 12.0
[load]
kind = "field"
[field]
enabled = true
speed_kmh = 5.5
[path]
kind = "test2"
[controller]
tau_dt_s = 0.15
)";

/// Which frames are "the last good frame" of a case.
enum class Stream { kOnset, kTargetAngle, kGuidance, kVtSwitch, kValveCommand, kWheelAngle, kGnssPosition };

// Frames delivered before the onset; with `past_onset`, also later good ones (a source that
// only stops when it notices the fault, e.g. on losing its address).
class LastFrameSink final : public can::FrameSink {
 public:
  LastFrameSink(Stream stream, int channel, bool past_onset)
      : stream_(stream), channel_(channel), past_onset_(past_onset) {}
  void OnFrame(const can::Frame& f, TimeNs t, int channel) override {
    if (channel != channel_ || (t >= kOnsetNs && !past_onset_) || !Matches(f)) return;
    if (t >= kOnsetNs && stream_ == Stream::kTargetAngle) {
      const auto d = can::DecodeTargetAngle(f);
      if (!d || std::fabs(d.value.target_angle_deg) > 10.0) return;  // a rogue's 20 deg is not good
    }
    last_ = t;
  }
  std::optional<TimeNs> last() const { return last_; }

 private:
  bool Matches(const can::Frame& f) const {
    switch (stream_) {
      case Stream::kOnset: return false;
      case Stream::kTargetAngle: return !f.extended && f.id == can::kTargetAngleId;
      case Stream::kGuidance:
      case Stream::kVtSwitch:
        return f.extended && can::PgnOf(f.id) == can::kGuidanceSystemCommandPgn &&
               can::SourceOf(f.id) == (stream_ == Stream::kGuidance ? ecu::kPathTrackerAddress : ecu::kVtAddress);
      case Stream::kValveCommand: return f.extended && can::PgnOf(f.id) == can::kAuxValveCommandPgnBase;
      case Stream::kWheelAngle: return !f.extended && f.id == can::kSteeredWheelAngleId;
      case Stream::kGnssPosition: return f.extended && can::PgnOf(f.id) == can::kGnssPositionPgn;
    }
    return false;
  }
  Stream stream_;
  int channel_;
  bool past_onset_;
  std::optional<TimeNs> last_;
};

int ChannelOf(Stream s) {
  return (s == Stream::kValveCommand || s == Stream::kWheelAngle) ? 2 : 1;
}

/// A node of the case's own on one channel: a flooder, a rival claimant, an unclaimed sender,
/// the VT's switch.
struct Rogue {
  enum class Kind { kNone, kFlood, kClaim, kClaimAndTarget, kGuidanceFrom, kVt };
  Kind kind = Kind::kNone;
  int channel = 1;
  std::uint8_t address = 0;
  can::Name name;
  double target_deg = 20.0;
};

struct Observation {
  ecu::EcuState state = ecu::EcuState::kStandby;
  ecu::EcuFault fault = ecu::EcuFault::kNone;
  bool pved_timed_out = false;
  ecu::TrackerFault tracker_fault = ecu::TrackerFault::kNone;
  std::uint64_t rejected = 0;
  std::optional<TimeNs> block_at;  ///< from here the valve stayed blocked to the end
  bool open_at_onset = false;
  bool open_at_end = false;
  bool blocked_until_reengage = false;  ///< recovery: blocked from block_at to the off -> on
  double max_abs_target_deg = 0.0;      ///< the ECU's target after the onset
};

enum class Kind { kBlock, kReject, kRecover };

struct CaseDef {
  const char* id;
  const char* fault;
  const char* expected;
  Kind kind = Kind::kBlock;
  bool field = false;
  bool guidance = false;
  bool with_vt = false;
  Stream reference = Stream::kOnset;
  std::vector<std::pair<NodeRole, PortFaultSpec>> port_faults;
  Rogue rogue;
  bool accept_tracker_name_only = false;
  std::function<bool(const Observation&)> reaction_ok;
};

PortFaultSpec At(PortFault f) {
  PortFaultSpec s;
  s.fault = f;
  s.onset_ns = kOnsetNs;
  return s;
}

PortFaultSpec Edit(TxEdit e, std::int64_t raw = 0) {
  PortFaultSpec s = At(PortFault::kTxEdit);
  s.edit = e;
  s.raw = raw;
  return s;
}

can::Name LowerThan(can::Name n) {
  n.identity_number = 1;  // same NAME fields, a lower identity: it wins the contention
  return n;
}

bool EcuFaulted(const Observation& o, ecu::EcuFault f) { return o.state == ecu::EcuState::kFault && o.fault == f; }

std::vector<CaseDef> Cases() {
  using ecu::EcuFault;
  const can::Name ecu_name = ecu::SteeringEcuConfig{}.name;
  const can::Name tracker_name = ecu::PathTrackerConfig{}.name;
  std::vector<CaseDef> c;
  c.push_back({"target-lost", "target source killed (Target Angle stops)", "ECU: target timeout, block",
               Kind::kBlock, false, false, false, Stream::kTargetAngle,
               {{NodeRole::kTargetSource, At(PortFault::kIsolate)}}, {}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetTimeout); }});
  c.push_back({"target-mode-invalid", "Target Angle mode byte 0x02 (invalid)", "frames malformed; target timeout, block",
               Kind::kBlock, false, false, false, Stream::kTargetAngle,
               {{NodeRole::kTargetSource, Edit(TxEdit::kTargetMode, 0x02)}}, {}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetTimeout); }});
  for (auto [id, label, raw] : {std::tuple{"target-plus-300", "Target Angle +300 deg", 30000},
                                std::tuple{"target-minus-327", "Target Angle -327.68 deg", -32768},
                                std::tuple{"target-0x7fff", "Target Angle raw 0x7FFF (+327.67 deg)", 0x7FFF}}) {
    c.push_back({id, label, "ECU: target out of range, block", Kind::kBlock, false, false, false,
                 Stream::kTargetAngle, {{NodeRole::kTargetSource, Edit(TxEdit::kTargetRaw, raw)}}, {}, false,
                 [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetOutOfRange); }});
  }
  c.push_back({"guidance-lost", "guidance system killed (Guidance System Command stops)",
               "ECU: guidance timeout, block", Kind::kBlock, false, true, false, Stream::kGuidance,
               {{NodeRole::kTargetSource, At(PortFault::kIsolate)}}, {}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kGuidanceTimeout); }});
  c.push_back({"vt-lost", "VT node killed while auto-steer is on (switch frame stops)",
               "ECU: VT switch timeout, block", Kind::kBlock, false, false, true, Stream::kVtSwitch, {},
               {Rogue::Kind::kVt, 1, ecu::kVtAddress, {}}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kVtTimeout); }});
  c.push_back({"ecu-killed", "steering ECU killed (silent on both channels)", "PVED-CC: command timeout, block",
               Kind::kBlock, false, false, false, Stream::kValveCommand,
               {{NodeRole::kEcuChannel1, At(PortFault::kIsolate)}, {NodeRole::kEcuChannel2, At(PortFault::kIsolate)}},
               {}, false, [](const Observation& o) { return o.pved_timed_out; }});
  c.push_back({"ch1-dropped", "channel 1 lost at the ECU (cable)", "ECU: target timeout, block", Kind::kBlock,
               false, false, false, Stream::kTargetAngle, {{NodeRole::kEcuChannel1, At(PortFault::kIsolate)}}, {},
               false, [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetTimeout); }});
  c.push_back({"ch2-dropped", "channel 2 lost at the ECU (cable)", "PVED-CC: command timeout, block",
               Kind::kBlock, false, false, false, Stream::kValveCommand,
               {{NodeRole::kEcuChannel2, At(PortFault::kIsolate)}}, {}, false,
               [](const Observation& o) { return o.pved_timed_out; }});
  c.push_back({"ecu-bus-off", "ECU bus-off on channel 2 (sends refused)", "PVED-CC: command timeout, block",
               Kind::kBlock, false, false, false, Stream::kValveCommand,
               {{NodeRole::kEcuChannel2, At(PortFault::kBusOff)}}, {}, false,
               [](const Observation& o) { return o.pved_timed_out; }});
  {
    PortFaultSpec d = At(PortFault::kRxDelay);
    d.delay_ns = 400 * kNsPerMs;
    c.push_back({"frames-delayed", "frames to the ECU on channel 1 delayed 400 ms", "ECU: target timeout, block",
                 Kind::kBlock, false, false, false, Stream::kTargetAngle, {{NodeRole::kEcuChannel1, d}}, {}, false,
                 [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetTimeout); }});
  }
  c.push_back({"sensor-lost", "wheel-angle sensor killed (0x105 stops)", "ECU: wheel angle timeout, block",
               Kind::kBlock, false, false, false, Stream::kWheelAngle, {{NodeRole::kSensor, At(PortFault::kIsolate)}},
               {}, false, [](const Observation& o) { return EcuFaulted(o, EcuFault::kWheelAngleTimeout); }});
  c.push_back({"sensor-frozen", "wheel angle frozen while the valve is open", "ECU: wheel does not follow the valve, block",
               Kind::kBlock, false, false, false, Stream::kWheelAngle,
               {{NodeRole::kSensor, Edit(TxEdit::kFreezeWheelAngle)}}, {}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kWheelAngleFrozen); }});
  c.push_back({"sensor-wrong-sign", "wheel angle reported with the wrong sign", "ECU: wheel moves against the valve, block",
               Kind::kBlock, false, false, false, Stream::kWheelAngle,
               {{NodeRole::kSensor, Edit(TxEdit::kNegateWheelAngle)}}, {}, false,
               [](const Observation& o) {
                 return EcuFaulted(o, EcuFault::kWheelAngleWrongDirection) || EcuFaulted(o, EcuFault::kWheelAngleFrozen);
               }});
  c.push_back({"address-lost-ch2", "a lower NAME claims the ECU's address on channel 2",
               "ECU: sends block, then silent; address lost", Kind::kBlock, false, false, false, Stream::kOnset, {},
               {Rogue::Kind::kClaim, 2, ecu::kSteeringEcuAddress, LowerThan(ecu_name)}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kAddressLost); }});
  c.push_back({"address-lost-ch1", "a lower NAME claims the ECU's address on channel 1",
               "ECU: address lost, block through channel 2", Kind::kBlock, false, false, false, Stream::kOnset, {},
               {Rogue::Kind::kClaim, 1, ecu::kSteeringEcuAddress, LowerThan(ecu_name)}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kAddressLost); }});
  c.push_back({"address-conflict-source", "a lower NAME claims the target source's address 0x1C",
               "source loses it and goes silent; target timeout, block", Kind::kBlock, false, false, false,
               Stream::kTargetAngle, {}, {Rogue::Kind::kClaim, 1, ecu::kPathTrackerAddress, LowerThan(tracker_name)},
               false, [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetTimeout); }});
  c.push_back({"address-takeover", "a foreign NAME takes 0x1C and sends Target Angle 20 deg (ecu.accept_names set)",
               "rogue frames rejected; target timeout, block", Kind::kBlock, false, false, false, Stream::kTargetAngle,
               {}, {Rogue::Kind::kClaimAndTarget, 1, ecu::kPathTrackerAddress, LowerThan(tracker_name), 20.0}, true,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetTimeout) && o.rejected > 0; }});
  c.push_back({"flood-ch1", "channel 1 flooded with identifier 0x000", "ECU: target timeout, block", Kind::kBlock,
               false, false, false, Stream::kTargetAngle, {}, {Rogue::Kind::kFlood, 1, 0, {}}, false,
               [](const Observation& o) { return EcuFaulted(o, EcuFault::kTargetTimeout); }});
  c.push_back({"flood-ch2", "channel 2 flooded with identifier 0x000", "PVED-CC: command timeout, block",
               Kind::kBlock, false, false, false, Stream::kValveCommand, {}, {Rogue::Kind::kFlood, 2, 0, {}}, false,
               [](const Observation& o) { return o.pved_timed_out; }});
  c.push_back({"gnss-latitude", "GNSS latitude -149 deg", "decoder rejects; tracker: auto-steer off; ECU standby, block",
               Kind::kBlock, true, false, false, Stream::kGnssPosition,
               {{NodeRole::kGnss, Edit(TxEdit::kLatitudeRaw, -1'490'000'000)}}, {}, false,
               [](const Observation& o) {
                 return o.tracker_fault == ecu::TrackerFault::kGnssRejected && o.state == ecu::EcuState::kStandby;
               }});
  c.push_back({"gnss-heading", "GNSS heading 6.552 rad (> 2 pi)", "decoder rejects; tracker: auto-steer off; ECU standby, block",
               Kind::kBlock, true, false, false, Stream::kGnssPosition,
               {{NodeRole::kGnss, Edit(TxEdit::kHeadingRaw, 65520)}}, {}, false,
               [](const Observation& o) {
                 return o.tracker_fault == ecu::TrackerFault::kGnssRejected && o.state == ecu::EcuState::kStandby;
               }});
  c.push_back({"gnss-lost", "GNSS/INS receiver killed", "tracker: GNSS stale, auto-steer off; ECU standby, block",
               Kind::kBlock, true, false, false, Stream::kGnssPosition, {{NodeRole::kGnss, At(PortFault::kIsolate)}},
               {}, false, [](const Observation& o) { return o.state == ecu::EcuState::kStandby; }});
  c.push_back({"unclaimed-guidance", "Guidance System Command 20 deg from 0x2A, which never claimed",
               "rejected and counted; steering undisturbed", Kind::kReject, false, true, false, Stream::kOnset, {},
               {Rogue::Kind::kGuidanceFrom, 1, 0x2A, {}, 20.0}, false,
               [](const Observation& o) { return o.rejected > 0 && o.max_abs_target_deg < 6.0; }});
  c.push_back({"own-address-guidance", "Guidance System Command 20 deg from the ECU's own address 0x19",
               "rejected and counted; steering undisturbed", Kind::kReject, false, true, false, Stream::kOnset, {},
               {Rogue::Kind::kGuidanceFrom, 1, ecu::kSteeringEcuAddress, {}, 20.0}, false,
               [](const Observation& o) { return o.rejected > 0 && o.max_abs_target_deg < 6.0; }});
  {
    PortFaultSpec bad = Edit(TxEdit::kTargetRaw, 30000);
    bad.end_ns = kOnsetNs + 100 * kNsPerMs;  // then the source sends good targets, "on", again
    c.push_back({"latched-recovery", "Target Angle +300 deg for 0.1 s, then good targets with auto-steer on",
                 "fault latched while 'on' continues; cleared by the operator's off -> on", Kind::kRecover, false,
                 false, false, Stream::kTargetAngle, {{NodeRole::kTargetSource, bad}}, {}, false,
                 [](const Observation& o) { return o.blocked_until_reengage && o.open_at_end; }});
  }
  return c;
}

class RogueNode {
 public:
  RogueNode(const Rogue& r, can::VirtualBus& bus)
      : r_(r), port_(bus), claimer_(r.kind == Rogue::Kind::kVt ? VtName() : can::Name{.identity_number = 0x2A, .manufacturer_code = 0x7FB, .function = 0x84, .device_class = 1, .self_configurable_address = false},
                                    r.kind == Rogue::Kind::kVt ? ecu::kVtAddress : 0x2A, port_) {}
  static can::Name VtName() {
    return can::Name{.identity_number = 0x38, .manufacturer_code = 0x7FA, .function = 0x1D, .device_class = 0,
                     .self_configurable_address = false};
  }
  void Tick(TimeNs now, double target_deg_now) {
    can::Frame f;
    TimeNs ts = 0;
    while (port_.Receive(f, ts)) claimer_.OnFrame(f, ts);
    switch (r_.kind) {
      case Rogue::Kind::kNone: return;
      case Rogue::Kind::kVt: {
        // The VT: claims 0x38, then its switch "on" every 100 ms until the onset (killed).
        if (!started_) {
          started_ = true;
          claimer_.Start(now);
        }
        claimer_.Tick(now);
        if (now >= kOnsetNs || !claimer_.CanSend(now) || now < next_) return;
        next_ = now + ecu::Schedule(ecu::MessageId::kGuidanceSystemCommand).period_ns;
        can::Frame vt;
        vt.id = can::ComposeId(3, can::kGuidanceSystemCommandPgn, ecu::kVtAddress, ecu::kSteeringEcuAddress);
        vt.extended = true;
        vt.dlc = 3;
        vt.data = {0x00, 0x00, 0x01, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
        port_.Send(vt, now);
        return;
      }
      default: break;
    }
    if (now < kOnsetNs) return;
    switch (r_.kind) {
      case Rogue::Kind::kFlood: {
        can::Frame flood;
        flood.id = 0x000;
        flood.extended = false;
        flood.dlc = 0;
        while (port_.Send(flood, now)) {
        }
        return;
      }
      case Rogue::Kind::kClaim:
      case Rogue::Kind::kClaimAndTarget:
        if (!claimed_) {
          claimed_ = true;
          port_.Send(can::Encode(can::AddressClaimed{r_.name}, r_.address), now);
        }
        if (r_.kind == Rogue::Kind::kClaimAndTarget && now >= next_) {
          next_ = now + 10 * kNsPerMs;
          port_.Send(can::Encode(can::TargetAngle{true, r_.target_deg}), now);
        }
        return;
      case Rogue::Kind::kGuidanceFrom:
        if (now >= next_) {
          next_ = now + 10 * kNsPerMs;
          const double kappa = 1e3 * std::tan(DegToRad(r_.target_deg)) / 2.2;
          port_.Send(can::Encode(can::GuidanceSystemCommand{kappa, can::CurvatureCommandStatus::kIntendedForSteering},
                                 r_.address, ecu::kSteeringEcuAddress),
                     now);
        }
        (void)target_deg_now;
        return;
      default: return;
    }
  }

 private:
  Rogue r_;
  can::VirtualBusPort port_;
  can::AddressClaimer claimer_;
  bool started_ = false;
  bool claimed_ = false;
  TimeNs next_ = 0;
};

std::string Describe(const Observation& o) {
  std::string s = fmt::format("ECU {}", ecu::ToString(o.state));
  if (o.fault != ecu::EcuFault::kNone) s += fmt::format(" ({})", ecu::ToString(o.fault));
  if (o.pved_timed_out) s += "; PVED-CC timed out";
  if (o.tracker_fault != ecu::TrackerFault::kNone) s += fmt::format("; tracker off ({})", ecu::ToString(o.tracker_fault));
  if (o.rejected > 0) s += fmt::format("; {} frames rejected", o.rejected);
  return s;
}

std::string ReasonOf(const Observation& o) {
  if (o.fault != ecu::EcuFault::kNone) return ecu::ToString(o.fault);
  if (o.tracker_fault != ecu::TrackerFault::kNone) return std::string("tracker: ") + ecu::ToString(o.tracker_fault);
  if (o.pved_timed_out) return "PVED-CC: no valve command for 300 ms";
  if (o.state == ecu::EcuState::kStandby) return "auto-steer off (tracker: GNSS stale)";
  return "-";
}

FaultRow Run(const CaseDef& def) {
  Scenario sc = ParseScenario(def.field ? kFieldScenario : kSineScenario, std::string("fault case ") + def.id);
  sim::SimConfig cfg = sc.sim;
  if (def.guidance) cfg.ecu.command_source = ecu::CommandSource::kGuidance;
  if (def.accept_tracker_name_only) cfg.ecu.accept_names = {can::EncodeName(ecu::PathTrackerConfig{}.name)};
  const TimeNs end = kOnsetNs + (def.kind == Kind::kRecover ? kRecoveryWindowNs : kWindowNs);
  cfg.duration_s = ToSeconds(end);  // the rig validates the config it is built with

  can::VirtualBus bus1(sim::ChannelParams(1));
  can::VirtualBus bus2(sim::ChannelParams(2));
  const bool claim_case = def.rogue.kind == Rogue::Kind::kClaim || def.rogue.kind == Rogue::Kind::kClaimAndTarget;
  LastFrameSink ref(def.reference, ChannelOf(def.reference), claim_case);
  bus1.AddSink(&ref);
  bus2.AddSink(&ref);
  sim::FaultInjector injector;
  sim::HilRig rig(cfg, bus1, bus2, /*with_ecu=*/true, /*with_tracker=*/true, &injector);
  for (const auto& [role, spec] : def.port_faults) injector.Arm(role, spec);
  Rogue rogue = def.rogue;
  if (def.with_vt) rogue.kind = Rogue::Kind::kVt;
  RogueNode rogue_node(rogue, rogue.channel == 1 ? bus1 : bus2);

  Observation o;
  std::optional<TimeNs> last_open;
  bool reengaged = false;
  bool opened_after_reengage = false;
  bool blocked_since_fault = true;
  std::optional<TimeNs> first_block_after_onset;
  const TimeNs reengage_at = kOnsetNs + kReengageAfterNs;
  const TimeNs dt = rig.step_ns();
  TimeNs next_node = 0;
  for (TimeNs now = 0; now <= end; now += dt) {
    if (now >= next_node) {
      next_node += kNodeTickNs;
      bus1.AdvanceTo(now);
      bus2.AdvanceTo(now);
      injector.SetTime(now);
      if (def.kind == Kind::kRecover && !reengaged && now >= reengage_at) {
        reengaged = true;
        rig.Reengage(now);
      }
      rogue_node.Tick(now, rig.TargetDeg(now));
      rig.ServiceNodes(now);
      const bool open = !rig.pved().blocked();
      if (now == kOnsetNs) o.open_at_onset = open || rig.ecu()->status().state == ecu::EcuState::kActive;
      if (now >= kOnsetNs) {
        if (open) last_open = now;
        if (!open && !first_block_after_onset) first_block_after_onset = now;
        if (first_block_after_onset && open && now < reengage_at) blocked_since_fault = false;
        if (reengaged && open) opened_after_reengage = true;
        if (now > kOnsetNs + 50 * kNsPerMs) {
          o.max_abs_target_deg = std::max(o.max_abs_target_deg, std::fabs(rig.ecu()->status().target_deg));
        }
      } else if (open) {
        last_open = now;
      }
    }
    rig.StepPlant(now);
  }
  const auto& st = rig.ecu()->status();
  o.state = st.state;
  o.fault = st.fault;
  o.rejected = st.rejected_frames;
  o.pved_timed_out = rig.pved().timed_out();
  if (rig.tracker()) o.tracker_fault = rig.tracker()->status().fault;
  o.open_at_end = !rig.pved().blocked() && st.state == ecu::EcuState::kActive;

  FaultRow row;
  row.id = def.id;
  row.fault = def.fault;
  row.expected = def.expected;
  row.block_case = def.kind != Kind::kReject;
  const TimeNs reference = ref.last().value_or(kOnsetNs);
  row.time_to_block_ms = std::numeric_limits<double>::quiet_NaN();
  switch (def.kind) {
    case Kind::kBlock:
      if (last_open && *last_open < end) o.block_at = *last_open + kNodeTickNs;
      if (o.block_at) row.time_to_block_ms = std::max(0.0, ToSeconds(*o.block_at - reference) * 1e3);
      row.pass = o.open_at_onset && o.block_at && *o.block_at - reference <= kBlockDeadlineNs && def.reaction_ok(o);
      break;
    case Kind::kReject:
      row.pass = o.open_at_onset && o.open_at_end && def.reaction_ok(o);
      break;
    case Kind::kRecover:
      o.blocked_until_reengage = first_block_after_onset && blocked_since_fault;
      if (first_block_after_onset) {
        row.time_to_block_ms = std::max(0.0, ToSeconds(*first_block_after_onset - reference) * 1e3);
      }
      row.pass = o.open_at_onset && first_block_after_onset &&
                 *first_block_after_onset - reference <= kBlockDeadlineNs && opened_after_reengage &&
                 def.reaction_ok(o);
      break;
  }
  row.observed = Describe(o);
  if (def.kind == Kind::kRecover) {
    row.observed = fmt::format("blocked {} until the operator's off -> on; then {}",
                               o.blocked_until_reengage ? "throughout" : "NOT throughout",
                               o.open_at_end ? "active again" : "still blocked");
  }
  if (!o.open_at_onset) row.observed += " (NOT engaged at the onset: case invalid)";
  row.reason = def.kind == Kind::kRecover ? "target angle out of range (latched)" : ReasonOf(o);
  if (def.kind == Kind::kReject) row.reason = fmt::format("{} frames rejected: the sender holds no claim", o.rejected);
  return row;
}

}  // namespace

int FaultMatrix::passed() const {
  int n = 0;
  for (const auto& r : rows) n += r.pass ? 1 : 0;
  return n;
}

std::string FaultRigScenario(const std::string& rig) {
  if (rig == "sine") return kSineScenario;
  if (rig == "field") return kFieldScenario;
  ThrowConfigError("--rig", rig, "unknown rig (sine or field)");
}

std::vector<std::string> FaultCaseIds() {
  std::vector<std::string> ids;
  for (const auto& c : Cases()) ids.emplace_back(c.id);
  return ids;
}

FaultRow RunFaultCase(const std::string& id) {
  for (const auto& c : Cases()) {
    if (id == c.id) return Run(c);
  }
  ThrowConfigError("--case", id, "unknown fault case (see `ehsteer faults --list`)");
}

FaultMatrix RunFaultMatrix() {
  FaultMatrix m;
  for (const auto& c : Cases()) m.rows.push_back(Run(c));
  return m;
}

std::vector<std::pair<NodeRole, PortFaultSpec>> PlantSideFaults(const std::string& id, TimeNs onset) {
  for (const auto& c : Cases()) {
    if (id != c.id) continue;
    bool ok = !c.port_faults.empty() && c.rogue.kind == Rogue::Kind::kNone && !c.with_vt && !c.field &&
              !c.guidance && c.kind == Kind::kBlock;
    for (const auto& [role, spec] : c.port_faults) ok = ok && (role == NodeRole::kTargetSource || role == NodeRole::kSensor);
    if (!ok) break;
    auto faults = c.port_faults;
    for (auto& [role, spec] : faults) {
      spec.onset_ns = onset;
      if (spec.end_ns >= 0) spec.end_ns += onset - kOnsetNs;
    }
    return faults;
  }
  ThrowConfigError("--fault", id, "not a fault of the twin's own nodes (target-*, sensor-*; see `ehsteer faults --list`)");
}

nlohmann::json ToJson(const FaultMatrix& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : m.rows) {
    rows.push_back({{"id", r.id},
                    {"fault", r.fault},
                    {"expected", r.expected},
                    {"observed", r.observed},
                    {"reason", r.reason},
                    {"time_to_block_ms", std::isnan(r.time_to_block_ms) ? nlohmann::json(nullptr)
                                                                        : nlohmann::json(r.time_to_block_ms)},
                    {"block_case", r.block_case},
                    {"pass", r.pass}});
  }
  return {{"cases", rows},
          {"passed", m.passed()},
          {"total", m.rows.size()},
          {"deadline_ms", ToSeconds(kBlockDeadlineNs) * 1e3}};
}

void PrintFaultMatrix(const FaultMatrix& m, std::ostream& out) {
  out << fmt::format("{:<24} {:>9}  {:<4}  {}\n", "case", "block ms", "ok", "fault / expected / observed / reason");
  for (const auto& r : m.rows) {
    const std::string t = std::isnan(r.time_to_block_ms) ? "-" : fmt::format("{:.1f}", r.time_to_block_ms);
    out << fmt::format("{:<24} {:>9}  {:<4}  {}\n", r.id, t, r.pass ? "pass" : "FAIL", r.fault)
        << fmt::format("{:<24} {:>9}  {:<4}  expected: {}\n", "", "", "", r.expected)
        << fmt::format("{:<24} {:>9}  {:<4}  observed: {}\n", "", "", "", r.observed)
        << fmt::format("{:<24} {:>9}  {:<4}  reason:   {}\n", "", "", "", r.reason);
  }
  double worst = 0.0;
  for (const auto& r : m.rows) {
    if (!std::isnan(r.time_to_block_ms)) worst = std::max(worst, r.time_to_block_ms);
  }
  out << fmt::format("{} of {} cases as expected ({:.0f} %), slowest block {:.1f} ms (deadline {:.0f} ms, measured at "
                     "the plant's valve input from the last good frame or the fault's onset, 1 ms resolution)\n",
                     m.passed(), m.rows.size(), m.rows.empty() ? 0.0 : 100.0 * m.passed() / m.rows.size(), worst,
                     ToSeconds(kBlockDeadlineNs) * 1e3);
}

}  // namespace ehsteer::experiments
