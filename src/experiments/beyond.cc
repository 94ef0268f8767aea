#include "experiments/beyond.h"

#include <algorithm>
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
      {"Test 2 line 5.5 km/h, tracking (EHPV, delay-comp. tracker)", "thesis/path-test2-ehpv.toml",
       "beyond/path-test2-ehpv-dc.toml", "rms_tracking_error_straight_m", 100.0, "cm", 4.0},
      {"Test 1 curves 2 km/h, tracking (EHPV, delay-comp. tracker)", "thesis/path-test1-ehpv.toml",
       "beyond/path-test1-ehpv-dc.toml", "rms_tracking_error_curve_m", 100.0, "cm", 5.0},
      {"line 10 km/h, tracking (EHPV, delay-comp. tracker)", "beyond/path-line-10kmh-ehpv.toml",
       "beyond/path-line-10kmh-ehpv-dc.toml", "rms_tracking_error_straight_m", 100.0, "cm", 5.0},
      {"tractor sine 2 km/h (EPS, delay-aware module)", "thesis/tractor-sine-2kmh-eps.toml",
       "beyond/tractor-sine-2kmh-eps-delay.toml", "rms_angle_error_deg", 1.0, "deg"},
      {"tractor sine 5.5 km/h (EPS, delay-aware module)", "thesis/tractor-sine-5.5kmh-eps.toml",
       "beyond/tractor-sine-5.5kmh-eps-delay.toml", "rms_angle_error_deg", 1.0, "deg"},
  };
}

std::uint64_t CountImpulses(Scenario sc) {
  ResolveDeadTime(sc);
  ResolveLoadOrifice(sc);
  return sim::RunSimulation(RepetitionConfig(sc, 0), sim::SimObservers{}).controller_impulses;
}

namespace {
// The impulse count's scenarios: the Test 2 line with the thesis controller (its rule, then the
// hysteresis) and with the Smith predictor.
const std::string kImpulseThesisFile = "thesis/path-test2-ehpv.toml";
const std::string kImpulseSmithFile = "beyond/path-test2-smith.toml";

std::string Count(const std::optional<std::uint64_t>& n) { return n ? std::to_string(*n) : "failed"; }

std::size_t FileIndex(const BeyondPlan& plan, const std::string& file) {
  return static_cast<std::size_t>(std::find(plan.files.begin(), plan.files.end(), file) - plan.files.begin());
}
}  // namespace

BeyondPlan PlanBeyond(const std::string& root, const std::vector<std::string>& sets) {
  namespace fs = std::filesystem;
  BeyondPlan plan;
  plan.rows = BeyondRows();
  auto add = [&](const std::string& file) {
    if (FileIndex(plan, file) < plan.files.size()) return;
    Scenario s = LoadScenario((fs::path(root) / file).string());
    ApplySettings(s, sets);
    plan.files.push_back(file);
    plan.scenarios.push_back(std::move(s));
  };
  for (const auto& r : plan.rows) {
    add(r.thesis_file);
    add(r.beyond_file);
  }
  add(kImpulseThesisFile);
  add(kImpulseSmithFile);
  return plan;
}

Task HysteresisImpulseTask(const BeyondPlan& plan, BeyondImpulses& impulses) {
  const Scenario& thesis = plan.scenarios[FileIndex(plan, kImpulseThesisFile)];
  return {thesis.sim.duration_s, [&impulses, &thesis] {
            try {
              Scenario s = thesis;
              ApplySetting(s, "controller.direction=\"hysteresis\"");
              impulses.hysteresis = CountImpulses(std::move(s));
            } catch (const std::exception& ex) {
              impulses.error = ex.what();
            }
          }};
}

BeyondRun ToBeyondRun(const nlohmann::json& doc) {
  BeyondRun r{doc["metrics"], doc["metrics_spread"], "", 0};
  const auto& reps = doc["repetitions"];
  if (reps.is_array() && !reps.empty()) r.first_impulses = reps[0].value("controller_impulses", std::uint64_t{0});
  return r;
}

BeyondResult CompareBeyond(const std::string& root, const std::vector<std::string>& sets, const std::string& out_dir,
                           std::ostream& out) {
  std::filesystem::create_directories(out_dir);
  const BeyondPlan plan = PlanBeyond(root, sets);  // all scenarios valid before any runs
  std::vector<BeyondRun> runs(plan.files.size());
  BeyondImpulses impulses;
  std::vector<Task> tasks = {HysteresisImpulseTask(plan, impulses)};
  for (std::size_t k = 0; k < plan.files.size(); ++k) {
    tasks.push_back({RunCost(plan.scenarios[k]), [&, k] {
                       try {
                         RunOptions ro;
                         ro.out_dir = out_dir;
                         ro.plots = false;
                         const RunOutput o = RunScenario(plan.scenarios[k], ro);
                         runs[k] = ToBeyondRun(o.doc);
                       } catch (const std::exception& ex) {
                         runs[k].error = ex.what();
                       }
                     }});
  }
  RunTasks(std::move(tasks));
  return ReportBeyond(plan, runs, impulses, out_dir, out);
}

BeyondResult ReportBeyond(const BeyondPlan& plan, const std::vector<BeyondRun>& runs, const BeyondImpulses& impulses,
                          const std::string& out_dir, std::ostream& out) {
  namespace fs = std::filesystem;
  BeyondResult res;
  res.rows = plan.rows;
  for (auto& r : res.rows) {
    const BeyondRun& a = runs.at(FileIndex(plan, r.thesis_file));
    const BeyondRun& b = runs.at(FileIndex(plan, r.beyond_file));
    if (!a.error.empty() || !b.error.empty()) {  // the thesis run's error first, as they ran
      r.error = !a.error.empty() ? a.error : b.error;
      r.met = false;
      continue;
    }
    r.thesis = MetricOrNan(a.metrics[r.metric], r.scale);
    r.thesis_sd = MetricOrNan(a.metrics_spread[r.metric], r.scale);
    r.beyond = MetricOrNan(b.metrics[r.metric], r.scale);
    r.beyond_sd = MetricOrNan(b.metrics_spread[r.metric], r.scale);
    r.target = r.absolute_target > 0.0 ? r.absolute_target : 0.5 * r.thesis;
    r.met = std::isfinite(r.beyond) && r.beyond <= r.target;
  }
  // The thesis rule's and the Smith predictor's counts from their rows' runs, the hysteresis's
  // from its own; a failed one is reported and left out.
  auto from_run = [&](const std::string& file, const char* which, std::optional<std::uint64_t>& count) {
    const BeyondRun& r = runs.at(FileIndex(plan, file));
    if (r.error.empty()) {
      count = r.first_impulses;
    } else {
      out << "impulse count failed (" << which << "): " << r.error << "\n";
    }
  };
  from_run(kImpulseThesisFile, "thesis rule", res.impulses_thesis);
  if (impulses.error.empty()) {
    res.impulses_hysteresis = impulses.hysteresis;
  } else {
    out << "impulse count failed (hysteresis): " << impulses.error << "\n";
  }
  from_run(kImpulseSmithFile, "smith", res.impulses_smith);

  out << "Beyond the thesis (same twin, scenarios, seeds; mean +- standard deviation of the repetitions):\n";
  out << fmt::format("{:<60} {:>20} {:>20} {:>12}  {}\n", "row", "thesis", "new", "target", "");
  for (const auto& r : res.rows) {
    if (!r.error.empty()) {
      out << fmt::format("{:<60} FAILED: {}  NOT MET\n", r.what, r.error);
      continue;
    }
    out << fmt::format("{:<60} {:>20} {:>20} {:>12}  {}\n", r.what, WithSpread(r.thesis, r.thesis_sd, r.unit),
                       WithSpread(r.beyond, r.beyond_sd, r.unit),
                       fmt::format("<= {} {}", Fmt(r.target), r.unit), r.met ? "met" : "NOT MET");
  }
  out << fmt::format("static-friction impulses on the Test 2 line (first repetition): thesis rule {}, "
                     "hysteresis (thesis controller) {}, smith {}\n",
                     Count(res.impulses_thesis), Count(res.impulses_hysteresis), Count(res.impulses_smith));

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
                         Count(res.impulses_thesis), Count(res.impulses_hysteresis), Count(res.impulses_smith));
  for (const auto& p : res.plots) e.plots.push_back(std::filesystem::path(p).filename().string());
  return e;
}

}  // namespace ehsteer::experiments
