#include "experiments/beyond.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "can/virtual_bus.h"
#include "experiments/plot.h"
#include "experiments/runner.h"
#include "sim/hil_simulation.h"

namespace ehsteer::experiments {

namespace {

constexpr TimeNs kNodeTickNs = kNsPerMs;  // as the closed loop services its nodes (sim/hil_simulation.cc)

std::string Fmt(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : std::string("-"); }

// "mean +- sd unit", or "value unit" for a single run (no spread).
std::string WithSpread(double v, double sd, const std::string& unit) {
  if (!std::isfinite(sd)) return fmt::format("{} {}", Fmt(v), unit);
  return fmt::format("{} +- {:.2g} {}", Fmt(v), sd, unit);
}

}  // namespace

std::vector<BeyondRow> BeyondRows() {
  return {
      {"HIL sine +-5 deg 0.25 Hz, no load", "thesis/hil-sine-p-dt-db-sf.toml", "beyond/hil-sine-smith.toml",
       "rms_angle_error_deg", 1.0, "deg"},
      {"HIL sine +-5 deg 0.25 Hz, 0-2300 N", "thesis/hil-sine-load-2300.toml", "beyond/hil-sine-load-2300-smith.toml",
       "rms_angle_error_deg", 1.0, "deg"},
      {"tractor sine 2 km/h (EHPV)", "thesis/tractor-sine-2kmh-ehpv.toml", "beyond/tractor-sine-2kmh-smith.toml",
       "rms_angle_error_deg", 1.0, "deg"},
      {"tractor sine 5.5 km/h (EHPV)", "thesis/tractor-sine-5.5kmh-ehpv.toml", "beyond/tractor-sine-5.5kmh-smith.toml",
       "rms_angle_error_deg", 1.0, "deg"},
      {"Test 2 line 5.5 km/h, tracking (EHPV)", "thesis/path-test2-ehpv.toml", "beyond/path-test2-smith.toml",
       "rms_tracking_error_straight_m", 100.0, "cm", 4.0},
      {"Test 1 curves 2 km/h, tracking (EHPV)", "thesis/path-test1-ehpv.toml", "beyond/path-test1-smith.toml",
       "rms_tracking_error_curve_m", 100.0, "cm", 5.0},
      {"tractor sine 2 km/h (EPS, delay-aware module)", "thesis/tractor-sine-2kmh-eps.toml",
       "beyond/tractor-sine-2kmh-eps-delay.toml", "rms_angle_error_deg", 1.0, "deg"},
      {"tractor sine 5.5 km/h (EPS, delay-aware module)", "thesis/tractor-sine-5.5kmh-eps.toml",
       "beyond/tractor-sine-5.5kmh-eps-delay.toml", "rms_angle_error_deg", 1.0, "deg"},
  };
}

std::uint64_t CountImpulses(Scenario sc) {
  ResolveDeadTime(sc);
  ResolveLoadOrifice(sc);
  const sim::SimConfig cfg = RepetitionConfig(sc, 0);
  can::VirtualBus bus1(sim::ChannelParams(1));
  can::VirtualBus bus2(sim::ChannelParams(2));
  sim::HilRig rig(cfg, bus1, bus2, /*with_ecu=*/true);
  const TimeNs dt_ns = rig.step_ns();
  const TimeNs end = FromSeconds(cfg.duration_s);
  TimeNs next_node = 0;
  for (TimeNs now = 0; now <= end && !rig.Finished(); now += dt_ns) {
    if (now >= next_node) {
      bus1.AdvanceTo(now);
      bus2.AdvanceTo(now);
      next_node += kNodeTickNs;
      rig.ServiceNodes(now);
    }
    rig.StepPlant(now);
  }
  return rig.ecu() ? rig.ecu()->status().controller.impulses : 0;
}

BeyondResult CompareBeyond(const std::string& root, const std::vector<std::string>& sets, const std::string& out_dir,
                           std::ostream& out) {
  namespace fs = std::filesystem;
  fs::create_directories(out_dir);
  BeyondResult res;
  res.rows = BeyondRows();
  auto load = [&](const std::string& rel) {
    Scenario s = LoadScenario((fs::path(root) / rel).string());
    ApplySettings(s, sets);
    return s;
  };
  // All scenarios valid before any runs.
  std::vector<std::pair<Scenario, Scenario>> pairs;
  for (const auto& r : res.rows) pairs.emplace_back(load(r.thesis_file), load(r.beyond_file));
  for (std::size_t i = 0; i < res.rows.size(); ++i) {
    auto& r = res.rows[i];
    try {
      RunOptions ro;
      ro.out_dir = out_dir;
      ro.plots = false;
      const auto a = RunScenario(pairs[i].first, ro);
      const auto b = RunScenario(pairs[i].second, ro);
      r.thesis = MetricOrNan(a.doc["metrics"][r.metric], r.scale);
      r.thesis_sd = MetricOrNan(a.doc["metrics_spread"][r.metric], r.scale);
      r.beyond = MetricOrNan(b.doc["metrics"][r.metric], r.scale);
      r.beyond_sd = MetricOrNan(b.doc["metrics_spread"][r.metric], r.scale);
      r.target = r.absolute_target > 0.0 ? r.absolute_target : 0.5 * r.thesis;
      r.met = std::isfinite(r.beyond) && r.beyond <= r.target;
    } catch (const std::exception& ex) {
      r.error = ex.what();
      r.met = false;
    }
  }
  // Impulses on the noisy Test 2 target: thesis rule, hysteresis on the thesis controller, smith.
  try {
    Scenario thesis = load("thesis/path-test2-ehpv.toml");
    Scenario hyst = thesis;
    ApplySetting(hyst, "controller.direction=\"hysteresis\"");
    res.impulses_thesis = CountImpulses(thesis);
    res.impulses_hysteresis = CountImpulses(hyst);
    res.impulses_smith = CountImpulses(load("beyond/path-test2-smith.toml"));
  } catch (const std::exception& ex) {
    out << "impulse count failed: " << ex.what() << "\n";
  }

  out << "Beyond the thesis (same twin, scenarios, seeds; mean +- standard deviation of the repetitions):\n";
  out << fmt::format("{:<48} {:>20} {:>20} {:>12}  {}\n", "row", "thesis", "new", "target", "");
  for (const auto& r : res.rows) {
    if (!r.error.empty()) {
      out << fmt::format("{:<48} FAILED: {}  NOT MET\n", r.what, r.error);
      continue;
    }
    out << fmt::format("{:<48} {:>20} {:>20} {:>12}  {}\n", r.what, WithSpread(r.thesis, r.thesis_sd, r.unit),
                       WithSpread(r.beyond, r.beyond_sd, r.unit),
                       fmt::format("<= {} {}", Fmt(r.target), r.unit), r.met ? "met" : "NOT MET");
  }
  out << fmt::format("static-friction impulses on the Test 2 line (first repetition): thesis rule {}, "
                     "hysteresis (thesis controller) {}, smith {}\n",
                     res.impulses_thesis, res.impulses_hysteresis, res.impulses_smith);

  std::vector<std::string> angle_labels, track_labels;
  std::vector<std::vector<double>> angle_v, angle_sd, track_v, track_sd;
  for (const auto& r : res.rows) {
    if (!r.error.empty()) continue;
    auto& labels = r.unit == "deg" ? angle_labels : track_labels;
    auto& v = r.unit == "deg" ? angle_v : track_v;
    auto& sd = r.unit == "deg" ? angle_sd : track_sd;
    labels.push_back(r.what);
    v.push_back({r.thesis, r.beyond, r.target});
    sd.push_back({r.thesis_sd, r.beyond_sd, 0.0});
  }
  const std::vector<std::string> series = {"thesis controller", "new controller", "target"};
  try {
    if (!angle_labels.empty()) {
      const std::string p = (fs::path(out_dir) / "beyond-rms-angle.svg").string();
      RenderBarChart("Beyond the thesis: RMS steered-angle error (whiskers: +- sd)", "RMS error (deg)", angle_labels,
                     series, angle_v, p, angle_sd);
      res.plots.push_back(p);
    }
    if (!track_labels.empty()) {
      const std::string p = (fs::path(out_dir) / "beyond-rms-tracking.svg").string();
      RenderBarChart("Beyond the thesis: RMS tracking error (whiskers: +- sd)", "RMS error (cm)", track_labels, series,
                     track_v, p, track_sd);
      res.plots.push_back(p);
    }
  } catch (const std::exception& ex) {
    out << "plot not drawn: " << ex.what() << "\n";
  }
  out << "wrote";
  for (const auto& p : res.plots) out << " " << p;
  out << "\n";
  return res;
}

ReportEntry BeyondReportEntry(const BeyondResult& res) {
  ReportEntry e;
  e.name = "beyond the thesis (issue 12): thesis controllers versus the new ones";
  for (const auto& r : res.rows) {
    if (!r.error.empty()) {
      e.notes += fmt::format("{}: FAILED ({}) - NOT MET\n", r.what, r.error);
      continue;
    }
    e.notes += fmt::format("{}: thesis {}, new {}, target <= {} {}: {}\n", r.what,
                           WithSpread(r.thesis, r.thesis_sd, r.unit), WithSpread(r.beyond, r.beyond_sd, r.unit),
                           Fmt(r.target), r.unit, r.met ? "met" : "NOT MET");
  }
  e.notes += fmt::format("static-friction impulses on the Test 2 line (first repetition): thesis rule {}, "
                         "hysteresis {}, smith {}\n",
                         res.impulses_thesis, res.impulses_hysteresis, res.impulses_smith);
  for (const auto& p : res.plots) e.plots.push_back(std::filesystem::path(p).filename().string());
  return e;
}

}  // namespace ehsteer::experiments
