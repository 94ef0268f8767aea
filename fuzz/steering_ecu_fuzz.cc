// A stateful harness for the steering ECU node (ecu/steering_ecu.h): the input is a program of
// operations on two fake channels - time steps (each followed by a Tick), Target Angle, wheel
// angle, Guidance System Command, Address Claimed, Request and arbitrary frames, and bursts of
// nominal traffic so the ECU gets engaged - run against an ECU in a drawn configuration
// (command source, plumbing).
// Properties, after every Tick:
//  - every Auxiliary Valve Command the ECU sends decodes, with |set-point| <= 250;
//  - whenever the ECU is not active, that command is block with 0 % flow, and the reported
//    set-point is 0;
//  - the reported set-point is within +-250; Tick never throws (an exception is a crash here).
#include <cmath>
#include <cstdlib>
#include <deque>
#include <utility>

#include <fmt/format.h>

#include "can/can_port.h"
#include "can/messages.h"
#include "ecu/network.h"
#include "ecu/steering_ecu.h"
#include "fuzz_support.h"

namespace ehsteer::fuzz {
namespace {

/// A channel end: frames queued for the ECU, frames the ECU sent since the last look.
class FakePort final : public can::CanPort {
 public:
  bool Send(const can::Frame& frame, TimeNs /*now*/) override {
    if (refuse_) return false;
    sent.push_back(frame);
    return true;
  }
  bool Receive(can::Frame& frame, TimeNs& timestamp) override {
    if (inbox.empty()) return false;
    frame = inbox.front().first;
    timestamp = inbox.front().second;
    inbox.pop_front();
    return true;
  }
  void Deliver(const can::Frame& frame, TimeNs t) {
    if (inbox.size() < kMaxQueued) inbox.emplace_back(frame, t);
  }
  void Refuse(bool refuse) { refuse_ = refuse; }

  std::deque<std::pair<can::Frame, TimeNs>> inbox;
  std::deque<can::Frame> sent;

 private:
  static constexpr std::size_t kMaxQueued = 256;  ///< a real receive queue is bounded too
  bool refuse_ = false;
};

can::Frame TargetAngleFrame(FuzzedDataProvider& in) {
  can::Frame f;
  f.id = can::kTargetAngleId;
  f.dlc = can::kTargetAngleDlc;
  f.data[0] = in.ConsumeBool() ? can::kTargetAngleModeOn : can::kTargetAngleModeOff;
  const auto raw = in.ConsumeIntegral<std::uint16_t>();
  f.data[1] = static_cast<std::uint8_t>(raw);
  f.data[2] = static_cast<std::uint8_t>(raw >> 8);
  return f;
}

can::Frame WheelAngleFrame(FuzzedDataProvider& in) {
  can::Frame f;
  f.id = can::kSteeredWheelAngleId;
  f.dlc = can::kSteeredWheelAngleDlc;
  const auto raw = in.ConsumeIntegral<std::uint16_t>();
  f.data[0] = static_cast<std::uint8_t>(raw);
  f.data[1] = static_cast<std::uint8_t>(raw >> 8);
  return f;
}

class Harness {
 public:
  explicit Harness(const ecu::SteeringEcuConfig& config) : ecu_(config, ch1_, ch2_) {}

  void Run(FuzzedDataProvider& in) {
    int ops = 0;
    while (in.remaining_bytes() > 0 && ++ops < kMaxOps) {
      switch (in.ConsumeIntegralInRange<int>(0, 10)) {
        case 0:
          Step(in.ConsumeIntegralInRange<TimeNs>(0, 20 * kNsPerMs));
          break;
        case 1:
          Step(in.ConsumeIntegralInRange<TimeNs>(0, 2 * kNsPerS));
          break;
        case 2:
          ch1_.Deliver(TargetAngleFrame(in), now_);
          break;
        case 3:
          ch2_.Deliver(WheelAngleFrame(in), now_);
          break;
        case 4: {
          can::Frame f;
          f.id = can::ComposeId(can::kGuidanceSystemCommandPriority, can::kGuidanceSystemCommandPgn,
                                in.ConsumeIntegral<std::uint8_t>(),
                                in.ConsumeBool() ? ecu::kSteeringEcuAddress : in.ConsumeIntegral<std::uint8_t>());
          f.extended = true;
          f.dlc = in.ConsumeIntegralInRange<std::uint8_t>(0, 8);
          for (std::uint8_t& b : f.data) b = in.ConsumeIntegral<std::uint8_t>();
          ch1_.Deliver(f, now_);
          break;
        }
        case 5: {  // a claim, often for the ECU's own address, on either channel
          can::AddressClaimed claim;
          claim.name = can::DecodeName(in.ConsumeIntegral<std::uint64_t>());
          const std::uint8_t sa =
              in.ConsumeBool() ? ecu::kSteeringEcuAddress : in.ConsumeIntegral<std::uint8_t>();
          (in.ConsumeBool() ? ch1_ : ch2_).Deliver(can::Encode(claim, sa), now_);
          break;
        }
        case 6: {
          const can::Frame f = can::Encode(can::Request{can::kAddressClaimedPgn},
                                           in.ConsumeIntegral<std::uint8_t>(),
                                           in.ConsumeIntegral<std::uint8_t>());
          (in.ConsumeBool() ? ch1_ : ch2_).Deliver(f, now_);
          break;
        }
        case 7:
          (in.ConsumeBool() ? ch1_ : ch2_).Deliver(ConsumeFrame(in), now_);
          break;
        case 8:
          (in.ConsumeBool() ? ch1_ : ch2_).Refuse(in.ConsumeBool());
          break;
        default:
          Nominal(in);
          break;
      }
    }
  }

 private:
  static constexpr int kMaxOps = 2000;

  /// Up to 1 s of a healthy network: target and wheel angle every 10 ms (and, for a guidance
  /// source, Guidance System Command), a Tick every millisecond.
  void Nominal(FuzzedDataProvider& in) {
    const int ms = in.ConsumeIntegralInRange<int>(1, 1000);
    const double target_deg = in.ConsumeFloatingPointInRange<double>(-40.0, 40.0);
    const double angle_deg = in.ConsumeFloatingPointInRange<double>(-50.0, 50.0);
    const double curvature_per_km = in.ConsumeFloatingPointInRange<double>(-400.0, 400.0);
    const bool on = in.ConsumeBool();
    for (int i = 0; i < ms; ++i) {
      if (i % 10 == 0) {
        ch1_.Deliver(can::Encode(can::TargetAngle{on, target_deg}), now_);
        ch2_.Deliver(can::Encode(can::SteeredWheelAngle{angle_deg}), now_);
        const auto status = on ? can::CurvatureCommandStatus::kIntendedForSteering
                               : can::CurvatureCommandStatus::kNotIntendedForSteering;
        ch1_.Deliver(can::Encode(can::GuidanceSystemCommand{curvature_per_km, status},
                                 ecu::kPathTrackerAddress, ecu::kSteeringEcuAddress),
                     now_);
      }
      Step(kNsPerMs);
    }
  }

  void Step(TimeNs dt) {
    now_ += dt;
    ecu_.Tick(now_);
    Check();
  }

  void Check() {
    const ecu::SteeringEcuStatus& s = ecu_.status();
    const bool active = s.state == ecu::EcuState::kActive;
    EHSTEER_FUZZ_CHECK(std::abs(s.setpoint) <= can::kValveSetPointMax,
                       fmt::format("reported set-point {}", s.setpoint));
    EHSTEER_FUZZ_CHECK(active || s.setpoint == 0,
                       fmt::format("set-point {} while {}", s.setpoint, ecu::ToString(s.state)));
    while (!ch2_.sent.empty()) {
      const can::Frame f = ch2_.sent.front();
      ch2_.sent.pop_front();
      if (!f.extended || can::PgnOf(f.id) < can::kAuxValveCommandPgnBase ||
          can::PgnOf(f.id) > can::kAuxValveCommandPgnBase + can::kMaxValveNumber) {
        continue;
      }
      const auto d = can::DecodeAuxValveCommand(f);
      EHSTEER_FUZZ_CHECK(d.ok, fmt::format("valve command does not decode: {}", d.reason));
      const int setpoint = can::SetPointOf(d.value);
      EHSTEER_FUZZ_CHECK(std::abs(setpoint) <= can::kValveSetPointMax,
                         fmt::format("valve set-point {}", setpoint));
      EHSTEER_FUZZ_CHECK(active || (d.value.state == can::ValveState::kBlock &&
                                    d.value.port_flow_pct == 0.0),
                         fmt::format("valve not blocked (state {}, flow {} %) while {} ({})",
                                     static_cast<int>(d.value.state), d.value.port_flow_pct,
                                     ecu::ToString(s.state), ecu::ToString(s.fault)));
    }
    ch1_.sent.clear();
  }

  FakePort ch1_;
  FakePort ch2_;
  ecu::SteeringEcu ecu_;
  TimeNs now_ = 0;
};

}  // namespace
}  // namespace ehsteer::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ehsteer;
  FuzzedDataProvider in(data, size);
  ecu::SteeringEcuConfig config;
  config.command_source =
      in.ConsumeBool() ? ecu::CommandSource::kGuidance : ecu::CommandSource::kTargetAngle;
  config.extend_is_left = in.ConsumeBool();
  fuzz::Harness harness(config);
  harness.Run(in);
  return 0;
}
