#include "apps/bench_command.h"

#include <chrono>
#include <cmath>

#include "can/messages.h"
#include "can/virtual_bus.h"
#include "control/smith_controller.h"
#include "control/steering_controller.h"
#include "sim/hil_simulation.h"

namespace ehsteer::apps {

namespace {
using Clock = std::chrono::steady_clock;

template <typename Controller = control::SteeringController>
double ControllerStepNs(const control::SteeringControllerParams& params = {}) {
  Controller c{params};
  constexpr int kSteps = 2'000'000;
  double sink = 0.0;
  const auto t0 = Clock::now();
  for (int i = 0; i < kSteps; ++i) {
    control::SteeringControllerInputs in;
    in.engaged = true;
    in.target_deg = 5.0 * std::sin(i * 1.5707963e-3);  // 0.25 Hz at 100 Hz
    in.measured_deg = in.target_deg - 0.3 + 1e-4 * (i % 7);
    sink += c.Step(in, 0.01).setpoint;
  }
  const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kSteps;
  if (sink == 12345.678) return -1;  // keeps the loop observable; never true in practice
  return ns;
}
// Encode + decode of the closed loop's three messages, in round trips per second.
double CodecRoundTripsPerS() {
  constexpr int kRounds = 1'000'000;
  std::uint64_t check = 0;
  const auto t0 = Clock::now();
  for (int i = 0; i < kRounds; ++i) {
    const double a = 0.001 * (i % 5000) - 2.5;
    const auto f1 = can::Encode(can::TargetAngle{true, a});
    const auto f2 = can::Encode(can::SteeredWheelAngle{a});
    const auto f3 = can::Encode(can::AuxValveCommandFromSetPoint(i % 501 - 250), 0x19);
    check += can::DecodeTargetAngle(f1).ok + can::DecodeSteeredWheelAngle(f2).ok +
             can::DecodeAuxValveCommand(f3).ok;
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return check == 3ull * kRounds ? 3.0 * kRounds / s : -1.0;  // -1: a codec failed
}

// Frames per wall second the virtual bus carries from one port to another (8-byte frames).
double VirtualBusFramesPerS() {
  can::VirtualBusParams p;
  p.bit_rate_bps = 500'000;
  can::VirtualBus bus(p);
  const int tx = bus.Attach();
  const int rx = bus.Attach();
  constexpr int kFrames = 1'000'000;
  can::Frame f = can::Encode(can::AuxValveCommandFromSetPoint(100), 0x19);
  TimeNs now = 0;
  int received = 0;
  const auto t0 = Clock::now();
  for (int i = 0; i < kFrames; ++i) {
    bus.Send(tx, f, now);
    now += 300 * kNsPerUs;  // longer than a frame: the bus is never the bottleneck
    bus.AdvanceTo(now);
    can::Frame g;
    TimeNs ts;
    while (bus.Receive(rx, g, ts)) ++received;
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return received == kFrames ? kFrames / s : -1.0;
}
// A field day in miniature: the Test 1 pattern (three rows, two 5 m U-turns) with rows long
// enough to take `simulated_s` at 2 km/h, EHPV with the full controller, field load and
// disturbances, GNSS/INS and the chained-form tracker on the bus.
sim::SimConfig FieldBenchConfig(double simulated_s) {
  sim::SimConfig c;
  c.name = "bench-field-test1";
  c.system = sim::SteeringSystem::kEhpv;
  c.pump_flow_lpm = 21.1;
  c.ecu.controller.dead_time = true;
  c.ecu.controller.dead_band = true;
  c.ecu.controller.static_friction = true;
  c.load.kind = sim::LoadKind::kField;
  auto& f = c.field;
  f.enabled = true;
  f.speed_kmh = 2.0;
  f.tractor.disturbances = true;
  f.path.kind = sim::PathKind::kTest1;
  const double turns_m = 2.0 * std::acos(-1.0) * f.path.test1.turn_radius_m;
  f.path.test1.line_length_m = std::max(10.0, (simulated_s * f.speed_m_s() - turns_m) / 3.0);
  const double length_m = 3.0 * f.path.test1.line_length_m + turns_m;
  c.duration_s = 1.2 * length_m / f.speed_m_s();  // an upper bound: the run ends at the path's end
  return c;
}
}  // namespace

nlohmann::json RunBenchmarks(double simulated_s, double field_s) {
  sim::SimConfig c;
  c.name = "bench-hil-sine";
  c.load.kind = sim::LoadKind::kHil;
  c.duration_s = simulated_s;
  const auto r = sim::RunSimulation(c);  // warm-up included in the figure: one long run
  nlohmann::json j;
  j["realtime_factor"] = simulated_s / r.wall_time_s;
  j["simulated_s"] = simulated_s;
  j["wall_s"] = r.wall_time_s;
  j["plant_step_s"] = c.plant_step_s;
  j["controller_step_ns"] = ControllerStepNs();
  control::SteeringControllerParams smith;  // issue 12: the Smith predictor (docs/controllers.md)
  smith.kind = control::ControllerKind::kSmith;
  j["smith_step_ns"] = ControllerStepNs<control::SmithController>(smith);
  j["codec_messages_per_s"] = CodecRoundTripsPerS();
  j["virtual_bus_frames_per_s"] = VirtualBusFramesPerS();
  if (field_s > 0.0) {
    const auto fr = sim::RunSimulation(FieldBenchConfig(field_s));
    j["field_realtime_factor"] = fr.duration_s / fr.wall_time_s;
    j["field_simulated_s"] = fr.duration_s;
    j["field_wall_s"] = fr.wall_time_s;
    j["field_path_completed"] = fr.path_completed;
    j["field_hour_wall_s"] = 3600.0 * fr.wall_time_s / fr.duration_s;
  }
  // Issue 9 section 4 raised the loop targets (docs/benchmarks.md states how far they are).
  j["targets"] = {{"realtime_factor_min", 10000},
                  {"field_realtime_factor_min", 5000},
                  {"controller_step_ns_max", 200},
                  {"field_hour_wall_s_max", 10}};
  return j;
}

}  // namespace ehsteer::apps
