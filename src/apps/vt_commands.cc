#include "apps/vt_commands.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "apps/can_commands.h"
#include "can/transport.h"
#include "common/error.h"
#include "ecu/realtime_loop.h"
#include "experiments/runner.h"
#include "experiments/scenario.h"
#include "sim/field.h"
#include "sim/hil_simulation.h"
#include "vt/vt_node.h"
#include "vt/vt_server.h"

namespace ehsteer::apps {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnVtSignal(int) { g_stop = true; }

void InstallSignalHandlers() {
  g_stop = false;
  std::signal(SIGINT, OnVtSignal);
  std::signal(SIGTERM, OnVtSignal);
}

constexpr auto kPublishPeriod = std::chrono::milliseconds(50);  // 20 Hz to the page
/// `live`: a closed page may reopen (reload) within this much wall time before the VT treats
/// the operator as gone (in `vt`, VtNodeConfig::display_timeout does it in bus time = wall time).
constexpr auto kDisplayGrace = std::chrono::seconds(2);
/// `live`: after the path's end the twin runs on this long (simulated), then stops.
constexpr TimeNs kAfterPathEndNs = 2 * kNsPerS;

vt::VtServerParams ServerParams(const std::string& listen, bool allow_remote) {
  vt::VtServerParams p;
  p.listen = vt::ParseListen(listen);
  p.allow_remote = allow_remote;
  return p;
}

/// The VT's view of the vehicle from a scenario: path, field origin, wheelbase, antenna, ECU.
struct VtSetup {
  vt::VtNodeConfig config;
  guidance::Path path;
  std::optional<vehicle::LocalFrame> frame;
};

VtSetup SetupFrom(const sim::SimConfig& sim) {
  VtSetup s;
  s.config.ecu_address = sim.ecu.address;
  s.config.wheelbase_m = sim.ecu.wheelbase_m;
  if (sim.field.enabled) {
    s.config.antenna_forward_m = sim.field.tractor.antenna_forward_m;
    s.path = sim::BuildPath(sim.field);
    s.frame = sim.field.Frame();
  }
  return s;
}

/// Today's steering ECU, in steer-ready mode, takes any Guidance System Command to its address
/// as the curvature command: the VT's 3-byte switch (curvature bytes 00 00 = -8032 /km) would
/// then read as a full-lock command. Refused until the ECU tells the VT's switch by its source.
void RequireTargetAngleMode(const sim::SimConfig& sim) {
  if (sim.ecu.command_source == ecu::CommandSource::kGuidance) {
    ThrowConfigError("ecu.command_source", "\"guidance\"",
                     "the VT's switch frame (PGN 44288, 00 00 01) would reach the steering ECU as "
                     "a curvature command; use \"target_angle\" with the VT (docs/vt.md)");
  }
}

void PrintStart(std::ostream& out, const vt::VtServer& server) {
  out << fmt::format("VT page: {}\n", server.Url())
      << fmt::format(
             "access token: {} (required on every start/stop; the page reads it from the URL)\n",
             server.token())
      << std::flush;
}

/// One line whenever the operator-visible state or its reason changes.
class StateLog {
 public:
  void Update(const vt::VtView& v, double t_s, std::ostream& out) {
    if (v.state == state_ && v.reason == reason_ && v.switch_on == on_) return;
    state_ = v.state;
    reason_ = v.reason;
    on_ = v.switch_on;
    out << fmt::format("[{:7.2f} s] auto-steer switch {}, {}: {}\n", t_s, on_ ? "ON" : "off",
                       vt::ToString(state_), reason_)
        << std::flush;
  }

 private:
  vt::EngageState state_ = vt::EngageState::kStandby;
  const char* reason_ = nullptr;
  bool on_ = false;
};

std::unique_ptr<can::CanPort> OpenPort(const std::string& field, const std::string& spec) {
  std::string error;
  std::unique_ptr<can::CanPort> port;
  try {
    port = can::OpenTransport(spec, &error);
  } catch (const ConfigError& e) {
    ThrowConfigError(field, spec, e.what());
  }
  if (!port) throw std::runtime_error(fmt::format("{} = {}: {}", field, spec, error));
  return port;
}

}  // namespace

int RunVt(const VtOptions& o, std::ostream& out) {
  if (o.can1.empty())
    ThrowConfigError("--can1", "\"\"", "a transport is required, e.g. udp:127.0.0.1:20031,20001");
  RequireInRange("--duration", o.duration_s, 0.0, 1e7);
  VtSetup setup;
  if (!o.config.empty()) {
    const experiments::Scenario sc = experiments::LoadScenario(o.config);
    RequireTargetAngleMode(sc.sim);
    setup = SetupFrom(sc.sim);
  }
  vt::VtServer server(ServerParams(o.listen, o.allow_remote));
  auto ch1 = OpenPort("--can1", o.can1);
  std::unique_ptr<can::CanPort> ch2;
  if (!o.can2.empty()) ch2 = OpenPort("--can2", o.can2);
  vt::VtNode node(setup.config, *ch1, ch2.get(), setup.path, setup.frame);
  server.SetPath(node.path());
  server.Start();
  out << fmt::format(
      "ehsteer vt: can1 {}{}{}, address 0x{:02X}\n", o.can1,
      o.can2.empty() ? " (no can2: steered angle from Guidance Machine Status, no set-point)"
                     : ", can2 " + o.can2 + " (listen only)",
      o.config.empty() ? "" : ", path and origin from " + o.config, setup.config.address);
  PrintStart(out, server);
  InstallSignalHandlers();
  const nlohmann::json extra = {
      {"mode", "bus"},  {"can1", o.can1},
      {"can2", o.can2}, {"config", o.config},
      {"rtk", nullptr}, {"rtk_source", "not on the bus (129025 carries no fix quality)"}};
  ecu::RealTimeLoop loop(kNsPerMs);
  const TimeNs end = o.duration_s > 0 ? loop.start_ns() + FromSeconds(o.duration_s) : 0;
  TimeNs next_publish = loop.start_ns();
  StateLog log;
  while (!g_stop) {
    const TimeNs wake = loop.WaitNext();
    if (end && wake >= end) break;
    const TimeNs now = can::MonotonicNowNs();  // the transports' receive time base
    node.SetDisplays(server.displays(), now);
    server.ServiceRequests(node, now);
    node.Tick(now);
    log.Update(node.view(), ToSeconds(wake - loop.start_ns()), out);
    if (wake >= next_publish) {
      next_publish += 50 * kNsPerMs;
      server.Publish(node, extra);
    }
  }
  server.Stop();
  out << fmt::format("VT stopped: {} switch frames sent, {} send failures\n",
                     node.view().switch_frames_sent, node.view().tx_failures);
  return 0;
}

int RunLive(const LiveOptions& o, std::ostream& out) {
  RequireInRange("--speed", o.speed, 0.05, 100.0);
  RequireInRange("--duration", o.duration_s, 0.0, 1e7);
  experiments::Scenario sc = experiments::LoadScenario(o.scenario, o.sets);
  if (sc.sim.system == sim::SteeringSystem::kEps) {
    ThrowConfigError(
        "system", "\"eps\"",
        "live needs the steering ECU in the loop: the EPS module follows Target Angle on its "
        "own and never hears the VT's switch (use an EHPV scenario)");
  }
  RequireTargetAngleMode(sc.sim);
  experiments::ResolveDeadTime(sc);
  experiments::ResolveLoadOrifice(sc);
  sc.sim.Validate();
  vt::VtServer server(ServerParams(o.listen, o.allow_remote));
  RunRecorder recorder(o.can_log, "");

  can::VirtualBus bus1(sim::ChannelParams(1));
  can::VirtualBus bus2(sim::ChannelParams(2));
  for (auto* sink : recorder.Sinks()) {
    bus1.AddSink(sink);
    bus2.AddSink(sink);
  }
  // The VT starts with the other nodes at t = 0 and announces "off" as soon as its claim is
  // through (250 ms), before the steering ECU may first engage (its claim ends later).
  can::VirtualBusPort vt1(bus1), vt2(bus2);
  VtSetup setup = SetupFrom(sc.sim);
  setup.config.display_timeout_ns = 100 * kNsPerMs;  // the wall-time grace is applied here
  vt::VtNode node(setup.config, vt1, &vt2, setup.path, setup.frame);
  sim::HilRig rig(sc.sim, bus1, bus2, /*with_ecu=*/true);
  server.SetPath(node.path());
  server.Start();
  const bool path = !setup.path.empty();
  out << fmt::format("ehsteer live: {} ({}), {} x real time, {}\n", sc.sim.name, o.scenario,
                     o.speed,
                     path ? fmt::format("path {:.1f} m", setup.path.length_m()) : "no path");
  out << "auto-steer starts OFF: until the operator presses start the steering ECU blocks the "
         "valve and "
         "the driver holds the wheel still (no column input), so the wheels keep their angle\n";
  PrintStart(out, server);
  InstallSignalHandlers();

  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  auto next_publish = wall0;
  auto display_seen = wall0;
  const TimeNs dt = rig.step_ns();
  const TimeNs sim_end = FromSeconds(sc.sim.duration_s);
  TimeNs t = 0;
  bool twin_running = true;
  TimeNs path_end_at = -1;
  std::string twin_state = "running";
  std::uint64_t fixes = 0, float_fixes = 0;
  std::string rtk = "no fix yet";
  StateLog log;
  while (!g_stop) {
    const auto wall = Clock::now();
    const double wall_s = std::chrono::duration<double>(wall - wall0).count();
    if (o.duration_s > 0 && wall_s >= o.duration_s) break;
    if (server.displays() > 0) display_seen = wall;
    const int displays = server.displays() > 0 || wall - display_seen < kDisplayGrace ? 1 : 0;
    // Simulated time follows the wall clock; at most 100 ms of it per pass, so the page keeps
    // being served when the machine cannot keep up (the achieved factor is published).
    const TimeNs target = std::min(FromSeconds(wall_s * o.speed), t + 100 * kNsPerMs);
    while (t < target) {
      bus1.AdvanceTo(t);
      bus2.AdvanceTo(t);
      if (twin_running) rig.ServiceNodes(t);
      node.SetDisplays(displays, t);
      server.ServiceRequests(node, t);
      node.Tick(t);
      if (twin_running) {
        for (TimeNs s = 0; s < kNsPerMs; s += dt) rig.StepPlant(t + s);
      }
      t += kNsPerMs;
      if (twin_running && rig.Finished() && path_end_at < 0) path_end_at = t;
      if (twin_running &&
          (t >= sim_end || (path_end_at >= 0 && t - path_end_at >= kAfterPathEndNs))) {
        twin_running = false;
        twin_state = path_end_at >= 0 ? "ended: path finished" : "ended: scenario duration reached";
        out << fmt::format("[{:7.2f} s] twin {} (the VT stays up; Ctrl-C to quit)\n", ToSeconds(t),
                           twin_state)
            << std::flush;
      }
    }
    if (rig.gnss()) {  // the receiver's last fix: RTK fixed, or float when it had to fall back
      const auto& g = rig.gnss()->stats();
      if (g.fixes != fixes) rtk = g.float_fixes != float_fixes ? "RTK float" : "RTK fixed";
      fixes = g.fixes;
      float_fixes = g.float_fixes;
    }
    log.Update(node.view(), ToSeconds(t), out);
    if (wall >= next_publish) {
      next_publish += kPublishPeriod;
      nlohmann::json extra = {
          {"mode", "live"},
          {"scenario", sc.sim.name},
          {"file", o.scenario},
          {"sim_time_s", ToSeconds(t)},
          {"speed", o.speed},
          {"achieved_speed", wall_s > 0 ? ToSeconds(t) / wall_s : 0.0},
          {"twin", twin_state},
          {"rtk", rig.gnss() ? nlohmann::json(rtk) : nlohmann::json(nullptr)},
          {"rtk_source", "the twin's GNSS receiver (129025 carries no fix quality)"}};
      server.Publish(node, extra);
    }
    std::this_thread::sleep_until(wall + std::chrono::milliseconds(1));
  }
  server.Stop();
  recorder.Finish();
  out << fmt::format("live stopped at {:.2f} s simulated; VT sent {} switch frames\n", ToSeconds(t),
                     node.view().switch_frames_sent);
  for (const auto& p : recorder.Paths()) out << "wrote " << p << "\n";
  return 0;
}

VtCommands::VtCommands(CLI::App& app) {
  vt_ = app.add_subcommand("vt", "the operator's virtual terminal: a bus node with a browser page");
  vt_->add_option("--can1", vt_options_.can1,
                  "channel 1 transport: udp:127.0.0.1:LOCAL,PEER... or socketcan:IFACE")
      ->required();
  vt_->add_option("--can2", vt_options_.can2,
                  "channel 2 transport, listened to only (wheel angle, set-point)");
  vt_->add_option("--config", vt_options_.config,
                  "field scenario: path, origin, wheelbase, antenna, ECU address");
  vt_->add_option("--listen", vt_options_.listen, "HTTP address (default 127.0.0.1:8080)");
  vt_->add_flag("--allow-remote", vt_options_.allow_remote,
                "allow a non-loopback --listen address");
  vt_->add_option("--duration", vt_options_.duration_s,
                  "wall seconds to run (default: until SIGINT)");

  live_ = app.add_subcommand(
      "live", "run a scenario in real time with the VT on its bus (open the printed URL)");
  live_->add_option("scenario", live_options_.scenario, "scenario TOML file")->required();
  live_->add_option("--set", live_options_.sets,
                    "override a key, e.g. --set field.initial_lateral_m=1");
  live_->add_option("--speed", live_options_.speed, "times real time (default 1)");
  live_->add_option("--listen", live_options_.listen, "HTTP address (default 127.0.0.1:8080)");
  live_->add_flag("--allow-remote", live_options_.allow_remote,
                  "allow a non-loopback --listen address");
  live_->add_option("--can-log", live_options_.can_log,
                    "record every frame of both channels as a candump log");
  live_->add_option("--duration", live_options_.duration_s,
                    "wall seconds to run (default: until SIGINT)");
}

bool VtCommands::Selected() const { return vt_->parsed() || live_->parsed(); }

int VtCommands::Run(std::ostream& out) const {
  if (vt_->parsed()) return RunVt(vt_options_, out);
  return RunLive(live_options_, out);
}

}  // namespace ehsteer::apps
