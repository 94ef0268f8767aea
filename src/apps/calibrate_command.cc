#include "apps/calibrate_command.h"

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "can/transport.h"
#include "common/error.h"
#include "ecu/realtime_loop.h"
#include "experiments/calibrate.h"
#include "experiments/runner.h"
#include "experiments/scenario.h"

namespace ehsteer::apps {

namespace {

std::atomic<bool> g_calibrate_stop{false};
extern "C" void OnCalibrateSignal(int) { g_calibrate_stop = true; }

// Time the valve keeps being commanded "block" after the end (the actuator's own timeout, 300 ms,
// would block it anyway; this makes the end explicit on the bus).
constexpr TimeNs kBlockTailNs = 300 * kNsPerMs;

std::string Opt(const std::optional<double>& v, const char* f) {
  return v ? fmt::format(fmt::runtime(f), *v) : std::string("n/a");
}

void PrintResult(const experiments::CalibrationResult& r, std::ostream& out) {
  out << fmt::format("dead band (set-point):       left {:>6}  right {:>6}\n", Opt(r.left.dead_band_setpoint, "{:.0f}"),
                     Opt(r.right.dead_band_setpoint, "{:.0f}"));
  out << fmt::format("breakaway pulse ({:.2f} s):   left {:>6}  right {:>6}  -> sf_impulse {:.0f}\n",
                     r.controller.sf_duration_s, Opt(r.left.breakaway_pulse, "{:.0f}"),
                     Opt(r.right.breakaway_pulse, "{:.0f}"), r.sf_impulse);
  out << fmt::format("maximum rate (deg/s):        left {:>6}  right {:>6}  -> max_rate_deg_s {:.2f}\n",
                     Opt(r.left.max_rate_deg_s, "{:.2f}"), Opt(r.right.max_rate_deg_s, "{:.2f}"), r.max_rate_deg_s);
  out << fmt::format("fit left:   setpoint = {:.3f} * exp({:.5f} * rate)  R2 = {:.4f} ({} points)\n", r.left.fit.a,
                     r.left.fit.b_per_deg_s, r.left.fit.r2, r.left.fit.points_used);
  out << fmt::format("fit right:  setpoint = {:.3f} * exp({:.5f} * rate)  R2 = {:.4f} ({} points)\n", r.right.fit.a,
                     r.right.fit.b_per_deg_s, r.right.fit.r2, r.right.fit.points_used);
  out << fmt::format("fit pooled: setpoint = {:.3f} * exp({:.5f} * rate)  R2 = {:.4f} ({} points)  (the controller's)\n",
                     r.fit.a, r.fit.b_per_deg_s, r.fit.r2, r.fit.points_used);
  out << fmt::format("dead time (sine-lag):        {} s\n", Opt(r.tau_dt_s, "{:.3f}"));
  const auto db = std::min(r.left.dead_band_setpoint.value_or(0.0), r.right.dead_band_setpoint.value_or(0.0));
  if (r.fit.a > 0.0 && r.fit.a < db - 5.0) {
    out << fmt::format("warning: transform a = {:.1f} is well below the dead band {:.0f}: the rate curve is not "
                       "exponential (R2 {:.3f}; a load on the cylinder?) and the dead-band term will not leave the "
                       "dead zone; calibrate unloaded, as the thesis did (docs/calibrate.md)\n",
                       r.fit.a, db, r.fit.r2);
  }
  out << fmt::format("calibration took {:.1f} s ({} set-points measured again: their directions disagreed)\n",
                     r.duration_s, r.rate_repeats);
  out << fmt::format("wheel angles while steering: {}, longest gap {:.1f} ms\n", r.angle_frames,
                     r.max_angle_gap_s * 1e3);
  if (r.AngleGapSuspect()) {
    out << fmt::format("warning: the wheel angle (0x105) paused for {:.0f} ms while it steered (a stalled sensor, "
                       "bus or host): the dead time and the rates may be off; calibrate again\n",
                       r.max_angle_gap_s * 1e3);
  }
}

}  // namespace

struct CalibrateCommand::Impl {
  CLI::App* cmd = nullptr;
  std::string scenario;
  std::string config;
  std::string can1, can2;
  std::vector<std::string> sets;
  std::string out = "out/calibrate";
  std::string check;
  bool no_check = false;
  bool yes = false;
  bool no_dead_time = false;
  bool sched_fifo = false;
  experiments::CalibrationOptions options;

  int RunTwin(std::ostream& out_stream);
  int RunCan(std::ostream& out_stream);
  int Finish(const experiments::CalibrationResult& r, const std::string& origin, const std::string& extra,
             std::ostream& o);
};

CalibrateCommand::CalibrateCommand(CLI::App& app) : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.cmd = app.add_subcommand("calibrate",
                             "identify dead band, impulse, valve transform, max rate and dead time through the "
                             "steering ECU's valve side; write a controller config and a report");
  m.cmd->add_option("scenario", m.scenario, "the twin to calibrate (scenario TOML); omit with --can1/--can2");
  m.cmd->add_option("--can1", m.can1, "channel 1 transport of a machine or `ehsteer plant`: udp:... or socketcan:IFACE");
  m.cmd->add_option("--can2", m.can2, "channel 2 transport (PVED-CC, wheel-angle sensor)");
  m.cmd->add_option("--config", m.config,
                    "over CAN: the ECU's config (addresses, controller gains) the calibration starts from");
  m.cmd->add_option("--set", m.sets, "override a key of SCENARIO / --config");
  m.cmd->add_option("--out", m.out, "output folder (default out/calibrate)");
  m.cmd->add_option("--check", m.check,
                    "twin: the scenario the calibrated controller is checked on (default: SCENARIO)");
  m.cmd->add_flag("--no-check", m.no_check, "twin: skip the check runs");
  m.cmd->add_flag("--yes", m.yes, "over CAN: do not ask before the first motion (tests, scripts)");
  m.cmd->add_flag("--sched-fifo", m.sched_fifo, "over CAN: ask for SCHED_FIFO (needs CAP_SYS_NICE)");
  m.cmd->add_flag("--no-dead-time", m.no_dead_time, "skip the closed-loop dead-time identification");
  m.cmd->add_option("--centre", m.options.centre_deg, "the angle the limits are around (deg, default 0)");
  m.cmd->add_option("--limit", m.options.limit_deg, "abort beyond centre +- this (deg, default 15)");
  m.cmd->add_option("--start", m.options.start_deg, "rate steps start at centre -+ this (deg, default 12)");
  m.cmd->add_option("--window", m.options.window_deg, "rate window centre +- this (deg, default 4)");
  m.cmd->add_option("--setpoints", m.options.setpoints, "set-points of the rate steps (default 40,50,...,250)")
      ->delimiter(',');
  m.cmd->add_option("--wheel-timeout", m.options.wheel_timeout_s, "abort after this long without 0x105 (s, default 0.2)");
  m.cmd->add_option("--manual-input", m.options.manual_input_deg,
                    "wheel motion not made by the valve that aborts (steering-wheel input, deg, default 0.5)");
}

CalibrateCommand::~CalibrateCommand() = default;

bool CalibrateCommand::Selected() const { return impl_->cmd->parsed(); }

int CalibrateCommand::Run(std::ostream& out) {
  auto& m = *impl_;
  m.options.dead_time = !m.no_dead_time;
  const bool over_can = !m.can1.empty() || !m.can2.empty();
  if (over_can && !m.scenario.empty()) {
    ThrowConfigError("scenario", m.scenario,
                     "give either SCENARIO (the twin, in process) or --can1/--can2 (a machine or `ehsteer plant`); "
                     "over CAN the ECU's config is --config FILE");
  }
  if (!over_can && m.scenario.empty()) {
    ThrowConfigError("scenario", "(not given)", "give SCENARIO (the twin) or --can1 SPEC --can2 SPEC (a machine)");
  }
  if (over_can && m.can1.empty()) ThrowConfigError("--can1", "(not set)", "--can2 needs --can1 (both channels)");
  if (over_can && m.can2.empty()) ThrowConfigError("--can2", "(not set)", "--can1 needs --can2 (both channels)");
  if (!over_can && !m.config.empty()) ThrowConfigError("--config", m.config, "only over CAN; on the twin SCENARIO is the config");
  if (!over_can && m.yes) ThrowConfigError("--yes", "true", "only over CAN (the twin asks nothing)");
  m.options.Validate();
  return over_can ? m.RunCan(out) : m.RunTwin(out);
}

int CalibrateCommand::Impl::Finish(const experiments::CalibrationResult& r, const std::string& origin,
                                   const std::string& extra, std::ostream& o) {
  PrintResult(r, o);
  const auto written = experiments::WriteCalibrationReport(r, out, origin, extra);
  o << "wrote";
  for (const auto& p : written) o << " " << p;
  o << "\n";
  if (!r.completed) {
    std::cerr << "error: calibration aborted: " << Printable(r.abort_reason) << " (the valve is blocked)\n";
    return 1;
  }
  o << "controller config: " << (std::filesystem::path(out) / "calibration.toml").string() << "\n";
  return 0;
}

int CalibrateCommand::Impl::RunTwin(std::ostream& o) {
  experiments::Scenario sc = experiments::LoadScenario(scenario, sets);
  experiments::Scenario check_sc;
  if (!no_check) {
    check_sc = check.empty() ? sc : experiments::LoadScenario(check, sets);
  }
  experiments::TwinCalibrationOptions to;
  to.calibration = options;
  o << fmt::format("ehsteer calibrate: the twin of {} (pump {} L/min, oil {} C), limits {:+.1f} +- {:.1f} deg\n",
                   scenario, sc.sim.pump_flow_lpm, sc.sim.plant.oil.temperature_c, options.centre_deg,
                   options.limit_deg)
      << std::flush;
  const auto r = experiments::CalibrateOnTwin(sc, to);
  std::string extra;
  if (r.completed && !no_check) {
    // The check: the same scenario, hand-set controller versus calibrated controller.
    experiments::RunOptions ro;
    ro.plots = false;
    ro.out_dir = (std::filesystem::path(out) / "check").string();
    experiments::Scenario hand = check_sc;
    hand.sim.name = check_sc.sim.name + "-hand-set";
    experiments::Scenario cal = check_sc;
    experiments::ApplySettings(cal, experiments::ControllerSettings(r));
    cal.sim.name = check_sc.sim.name + "-calibrated";
    const auto rh = experiments::RunScenario(hand, ro);
    const auto rc = experiments::RunScenario(cal, ro);
    const double rms_h = experiments::MetricOrNan(rh.doc["metrics"]["rms_angle_error_deg"]);
    const double rms_c = experiments::MetricOrNan(rc.doc["metrics"]["rms_angle_error_deg"]);
    const auto& hp = hand.sim.ecu.controller;
    const std::string line1 =
        fmt::format("check on {}: rms_angle_error_deg hand-set {:.4f} (a {:.3f}, b {:.4f}, sf_impulse {:.0f}, "
                    "tau_DT {:.3f} s by {}) ",
                    check_sc.sim.name, rms_h, hp.transform_a, hp.transform_b_per_deg_s, hp.sf_impulse,
                    rh.doc["config"].contains("tau_dt_s") ? rh.doc["config"]["tau_dt_s"].get<double>() : hp.tau_dt_s,
                    check_sc.tau_dt_given ? "the file" : ToString(check_sc.tau_dt_method));
    const std::string line2 = fmt::format("calibrated {:.4f} ({})", rms_c,
                                          rms_c <= rms_h ? "as well or better" : "WORSE than hand-set");
    o << line1 << line2 << "\n";
    extra = "## Check on the twin\n\n`" + Printable(check_sc.sim.name) + "`: RMS angle error hand-set " +
            fmt::format("{:.4f} deg, calibrated {:.4f} deg.\n", rms_h, rms_c);
  }
  return Finish(r, scenario, extra, o);
}

int CalibrateCommand::Impl::RunCan(std::ostream& o) {
  experiments::Scenario sc = config.empty() ? experiments::ParseScenario("", "built-in defaults", sets)
                                            : experiments::LoadScenario(config, sets);
  std::string error;
  auto ch1 = can::OpenTransport(can1, &error);
  if (!ch1) ThrowConfigError("--can1", can1, error);
  auto ch2 = can::OpenTransport(can2, &error);
  if (!ch2) ThrowConfigError("--can2", can2, error);
  experiments::Calibrator cal(options, sc.sim.ecu, *ch1, *ch2);
  o << fmt::format("ehsteer calibrate: can1 {}, can2 {}, address 0x{:02X}, valve {}, limits {:+.1f} +- {:.1f} deg\n",
                   can1, can2, sc.sim.ecu.address, sc.sim.ecu.valve_number, options.centre_deg, options.limit_deg)
      << std::flush;
  // Until the operator confirms nothing moves: SIGINT at the prompt ends the process the default
  // way (the PVED-CC blocks on its own timeout). From the first motion on, it aborts the node.
  g_calibrate_stop = false;
  if (sched_fifo) {
    std::string why;
    o << (ecu::RealTimeLoop::EnableSchedFifo(50, &why) ? std::string("SCHED_FIFO priority 50\n")
                                                       : "warning: " + why + " - running with the normal scheduler\n");
  }
  ecu::RealTimeLoop loop(kNsPerMs);
  const TimeNs wait_for_ready = 3 * kNsPerS;
  TimeNs next_status = loop.start_ns() + kNsPerS;
  bool asked = false;
  TimeNs finished_at = 0;
  // The wake-ups while it steers (deadlines after the confirmation: the prompt's wait is no stall).
  ecu::LatenessHistogram late;
  TimeNs confirmed_at = std::numeric_limits<TimeNs>::max();
  while (true) {
    const TimeNs deadline = loop.WaitNext();
    // The clock, not the deadline: after the prompt the loop catches up on missed deadlines.
    const TimeNs now = ecu::MonotonicNs();
    if (deadline > confirmed_at) late.Add(now - deadline);
    cal.Tick(now);
    if (g_calibrate_stop && !cal.finished()) cal.Abort("interrupted (SIGINT / SIGTERM)");
    if (cal.state() == experiments::CalibratorState::kClaiming && now - loop.start_ns() > wait_for_ready) {
      cal.Abort(cal.have_angle() ? "the address claim did not complete within 3 s"
                                 : "no Primary Steered Wheel Angle (0x105) on --can2 within 3 s");
    }
    if (cal.state() == experiments::CalibratorState::kReady && !asked) {
      asked = true;
      o << fmt::format("the wheel is at {:+.2f} deg. The calibration steers between {:+.1f} and {:+.1f} deg "
                       "(raise the front axle or drive slowly, hands off the steering wheel; any steering-wheel "
                       "input aborts).\n",
                       cal.measured_deg(), options.centre_deg - options.limit_deg,
                       options.centre_deg + options.limit_deg);
      bool go = yes;
      if (!yes) {
        o << "type yes to start: " << std::flush;
        std::string answer;
        go = static_cast<bool>(std::getline(std::cin, answer)) && answer == "yes";
      }
      if (!go) {
        cal.Abort("the operator did not confirm (answer \"yes\", or pass --yes)");
      } else {
        std::signal(SIGINT, OnCalibrateSignal);
        std::signal(SIGTERM, OnCalibrateSignal);
        confirmed_at = ecu::MonotonicNs();
        cal.Confirm(confirmed_at);
      }
    }
    if (now >= next_status) {
      next_status = now + kNsPerS;
      o << fmt::format("[{:6.1f} s] {}: angle {:+6.2f} set-point {:+4d} sent {}\n", ToSeconds(now - loop.start_ns()),
                       cal.phase(), cal.measured_deg(), cal.setpoint(), cal.commands_sent())
        << std::flush;
    }
    if (cal.finished()) {
      if (finished_at == 0) finished_at = now;
      if (now - finished_at >= kBlockTailNs) break;  // "block" sent every 10 ms meanwhile
    }
  }
  // The timing figures (dead time, rates) are only as good as this loop's wake-ups: say how late
  // they were, in the output and the report, and warn when a stall reached two control periods.
  const double max_late_ms = ToSeconds(late.max_ns) * 1e3;
  std::string schedule = fmt::format("schedule: {}\n", late.ToString());
  if (late.max_ns > 20 * kNsPerMs) {
    schedule += fmt::format("warning: this process woke up as much as {:.0f} ms late ({} periods more than 5 ms): "
                            "the dead time and the rates may be off; rerun on an idle host (--sched-fifo helps)\n",
                            max_late_ms, late.Over(5 * kNsPerMs));
  }
  o << schedule;
  return Finish(cal.result(), fmt::format("--can1 {} --can2 {}{}", can1, can2, config.empty() ? "" : " --config " + config),
                "## Host timing\n\n```\n" + schedule + "```\n", o);
}

}  // namespace ehsteer::apps
