#include "experiments/runner.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <span>

#include <fmt/format.h>

#include "common/error.h"
#include "experiments/identify.h"
#include "experiments/metrics.h"
#include "experiments/plot.h"
#include "guidance/path_file.h"
#include "guidance/tracking_error.h"

namespace ehsteer::experiments {

namespace {

nlohmann::json Opt(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::size_t FirstIndexAtOrAfter(const std::vector<double>& t, double t0) {
  std::size_t i = 0;
  while (i < t.size() && t[i] < t0) ++i;
  return i;
}

// Columns 1-14 always; 15-18 (x_m, y_m, yaw_deg, tracker_lateral_m) in field tests, and 19
// (tracking_error_m, the true signed error against the path) with a path.
void WriteCsv(const std::string& path, const sim::SimSeries& s, const std::vector<double>& tracking_m) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path));
  const bool field = s.x_m.size() == s.t_s.size() && !s.x_m.empty();
  out << "time_s,target_deg,measured_deg,angle_deg,setpoint,spool,p_a_bar,p_b_bar,p_pump_bar,"
         "load_n,ehpv_flow_lpm,column_deg,deflection_deg,motor_torque_nm"
      << (field ? ",x_m,y_m,yaw_deg,tracker_lateral_m" : "")
      << (field && tracking_m.size() == s.t_s.size() ? ",tracking_error_m\n" : "\n");
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    out << fmt::format("{:.3f},{:.4f},{:.4f},{:.4f},{:.1f},{:.4f},{:.3f},{:.3f},{:.3f},{:.1f},{:.3f},{:.3f},{:.3f},{:.4f}",
                       s.t_s[i], s.target_deg[i], s.measured_deg[i], s.angle_deg[i], s.setpoint[i],
                       s.spool[i], s.p_a_bar[i], s.p_b_bar[i], s.p_pump_bar[i], s.load_n[i],
                       s.ehpv_flow_lpm[i], s.column_deg[i], s.deflection_deg[i], s.motor_torque_nm[i]);
    if (field) {
      out << fmt::format(",{:.4f},{:.4f},{:.3f},{:.4f}", s.x_m[i], s.y_m[i], s.yaw_deg[i], s.tracker_lateral_m[i]);
      if (tracking_m.size() == s.t_s.size()) out << fmt::format(",{:.4f}", tracking_m[i]);
    }
    out << "\n";
  }
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("error writing {}", path));
}

}  // namespace

double ResolveDeadTime(Scenario& s) {
  if (!s.tau_dt_given && s.sim.system == sim::SteeringSystem::kEhpv &&
      s.sim.ecu.controller.dead_time_enabled) {
    s.sim.ecu.controller.tau_dt_s = IdentifyDeadTime(s.sim, s.tau_dt_method);
  }
  return s.sim.ecu.controller.tau_dt_s;
}

double ResolveLoadOrifice(Scenario& s) {
  auto& load = s.sim.load;
  if (load.kind != sim::LoadKind::kHil || load.orifice_area_mm2 > 0.0 || load.peak_load_n <= 0.0) {
    return load.orifice_area_mm2;
  }
  constexpr int kMaxRuns = 8;
  constexpr double kTolerance = 0.03;
  const double wanted = load.peak_load_n;
  sim::SimConfig c = s.sim;
  c.sinks.clear();
  double area_mm2 = sim::HilOrificeAreaM2(c) * 1e6;
  for (int i = 0; i < kMaxRuns; ++i) {
    c.load.orifice_area_mm2 = area_mm2;
    const double peak = PeakAbs(sim::RunSimulation(c).series.load_n);
    if (!(peak > 0.0)) break;  // the wheel never moved: keep the nominal orifice
    if (std::fabs(peak - wanted) <= kTolerance * wanted || i + 1 == kMaxRuns) break;
    area_mm2 *= std::sqrt(peak / wanted);
  }
  load.orifice_area_mm2 = area_mm2;
  return area_mm2;
}

double MetricOrNan(const nlohmann::json& v, double k) {
  return v.is_number() ? k * v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json ComputeMetrics(const Scenario& sc, const sim::SimResult& r, const guidance::Path* given_path) {
  const auto& s = r.series;
  const auto& target = sc.sim.target;
  // With a path the tracker sets the target: the test-signal metrics do not apply.
  const bool tracking = sc.sim.field.enabled && sc.sim.field.path.kind != sim::PathKind::kNone;
  // A plant whose target comes from another process (`ehsteer plant --no-tracker`) logs it as NaN.
  const bool have_target = std::all_of(s.target_deg.begin(), s.target_deg.end(), [](double v) { return std::isfinite(v); });
  const bool step = have_target && !tracking && target.kind == sim::TargetKind::kStep;
  const bool sine = have_target && !tracking && target.kind == sim::TargetKind::kSine;
  nlohmann::json m;
  const double window = step ? target.start_s : sc.metrics_start_s;
  const std::size_t i0 = FirstIndexAtOrAfter(s.t_s, window);
  m["rms_angle_error_deg"] = have_target ? nlohmann::json(RmsError(s.target_deg, s.measured_deg, i0)) : nlohmann::json(nullptr);
  m["first_motion_s"] = step || sine ? Opt(FirstMotionS(s.t_s, s.measured_deg, target.start_s,
                                                        sc.first_motion_threshold_deg))
                                     : nlohmann::json(nullptr);
  if (step) {
    std::vector<double> dp(s.t_s.size());
    for (std::size_t i = 0; i < dp.size(); ++i) dp[i] = s.p_a_bar[i] - s.p_b_bar[i];
    m["pressure_onset_s"] = Opt(FirstMotionS(s.t_s, dp, target.start_s, 0.5));
    m["settle_s"] = Opt(SettlingTimeS(s.t_s, s.measured_deg, target.start_s));
    const std::size_t is = FirstIndexAtOrAfter(s.t_s, target.start_s);
    const double y0 = is < s.measured_deg.size() ? s.measured_deg[is] : 0.0;
    m["steady_state_error_pct"] =
        SteadyStateErrorPct(s.t_s, s.measured_deg, target.offset_deg + target.amplitude_deg, y0);
  } else {
    m["pressure_onset_s"] = nullptr;
    m["settle_s"] = nullptr;
    m["steady_state_error_pct"] = nullptr;
  }
  if (sine) {
    std::vector<double> t(s.t_s.begin() + static_cast<long>(i0), s.t_s.end());
    std::vector<double> a(s.target_deg.begin() + static_cast<long>(i0), s.target_deg.end());
    std::vector<double> b(s.measured_deg.begin() + static_cast<long>(i0), s.measured_deg.end());
    m["lag_s"] = Opt(LagS(t, a, b, 1.5));
    const auto stall = StallAfterReversal(s.t_s, s.target_deg, s.measured_deg, 0.05, sc.metrics_start_s);
    m["max_stall_after_reversal_s"] = Opt(stall.max_s);
    m["mean_stall_after_reversal_s"] = Opt(stall.mean_s);
  } else {
    m["lag_s"] = nullptr;
    m["max_stall_after_reversal_s"] = nullptr;
    m["mean_stall_after_reversal_s"] = nullptr;
  }
  m["peak_load_n"] = PeakAbs(s.load_n);
  // Field tests with a path: tracking error of the rear-axle centre against the path geometry.
  m["rms_tracking_error_straight_m"] = nullptr;
  m["rms_tracking_error_curve_m"] = nullptr;
  if (sc.sim.field.enabled && sc.sim.field.path.kind != sim::PathKind::kNone && s.x_m.size() > i0) {
    const guidance::Path built = given_path ? guidance::Path{} : sim::BuildPath(sc.sim.field);
    const guidance::Path& path = given_path ? *given_path : built;
    const auto te = guidance::ComputeTrackingError(
        path, std::span<const double>(s.x_m).subspan(i0), std::span<const double>(s.y_m).subspan(i0));
    if (te.straight_samples > 0) m["rms_tracking_error_straight_m"] = te.rms_straight_m;
    if (te.rms_curve_m) m["rms_tracking_error_curve_m"] = *te.rms_curve_m;
  }
  m["bus_load_ch1_pct"] = r.bus_load_ch1_pct;
  m["bus_load_ch2_pct"] = r.bus_load_ch2_pct;
  return m;
}

namespace {

// Mean and sample standard deviation (n - 1) of each metric over the repetitions; null where
// any repetition has no value (and the spread of a single run).
void Aggregate(const std::vector<nlohmann::json>& runs, nlohmann::json& mean, nlohmann::json& spread) {
  mean = nlohmann::json::object();
  spread = nlohmann::json::object();
  for (const auto& [key, first] : runs.front().items()) {
    std::vector<double> v;
    for (const auto& r : runs) {
      if (r[key].is_number()) v.push_back(r[key].get<double>());
    }
    if (v.size() != runs.size()) {
      mean[key] = nullptr;
      spread[key] = nullptr;
      continue;
    }
    double sum = 0.0;
    for (double x : v) sum += x;
    const double mu = sum / static_cast<double>(v.size());
    mean[key] = mu;
    if (v.size() < 2) {
      spread[key] = nullptr;
      continue;
    }
    double ss = 0.0;
    for (double x : v) ss += (x - mu) * (x - mu);
    spread[key] = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
}

std::string RepCsvPath(const std::string& base, int i) {
  return i == 0 ? base + ".csv" : fmt::format("{}-rep{}.csv", base, i + 1);
}


}  // namespace

RunOutput RunScenario(Scenario sc, const RunOptions& opt) {
  RunOutput out;
  const double tau = ResolveDeadTime(sc);
  const bool orifice_searched = sc.sim.load.kind == sim::LoadKind::kHil &&
                                sc.sim.load.orifice_area_mm2 <= 0.0 && sc.sim.load.peak_load_n > 0.0;
  ResolveLoadOrifice(sc);
  std::filesystem::create_directories(opt.out_dir);
  const std::string base = (std::filesystem::path(opt.out_dir) / sc.sim.name).string();
  const int reps = sc.repetitions;
  const bool field = sc.sim.field.enabled;
  const bool has_path = field && sc.sim.field.path.kind != sim::PathKind::kNone;
  const guidance::Path path = has_path ? sim::BuildPath(sc.sim.field) : guidance::Path{};  // once per run

  std::vector<nlohmann::json> rep_metrics;
  nlohmann::json rep_docs = nlohmann::json::array();
  double simulated_before = 0.0;
  for (int i = 0; i < reps; ++i) {
    sim::SimConfig cfg = RepetitionConfig(sc, i);
    if (i > 0) cfg.sinks.clear();  // CAN logs and captures record the first repetition
    sim::ProgressFn progress;
    if (opt.progress) {  // (simulated so far over all repetitions, the most it can be)
      const double total = cfg.duration_s * reps;
      progress = [&opt, total, simulated_before](double done, double) { opt.progress(simulated_before + done, total); };
    }
    sim::SimResult r = sim::RunSimulation(cfg, progress);
    simulated_before += r.duration_s;
    const std::string csv = RepCsvPath(base, i);
    std::vector<double> tracking;  // the true signed error of every sample, for the CSV and plot
    if (has_path && !r.series.x_m.empty()) {
      tracking = guidance::ComputeTrackingError(path, r.series.x_m, r.series.y_m).errors_m;
    }
    WriteCsv(csv, r.series, tracking);
    rep_metrics.push_back(ComputeMetrics(sc, r, has_path ? &path : nullptr));
    rep_docs.push_back({{"repetition", i + 1},
                        {"sensor_seed", cfg.plant.sensor.seed},
                        {"csv", csv},
                        {"simulated_s", r.duration_s},
                        {"wall_time_s", r.wall_time_s},
                        {"path_completed", has_path ? nlohmann::json(r.path_completed) : nlohmann::json(nullptr)},
                        {"metrics", rep_metrics.back()}});
    if (i == 0) {
      out.result = std::move(r);
    } else {
      out.result.wall_time_s += r.wall_time_s;
    }
  }
  out.csv_path = RepCsvPath(base, 0);
  out.json_path = base + ".json";

  nlohmann::json doc;
  doc["scenario"] = sc.sim.name;
  doc["file"] = sc.path;
  doc["description"] = sc.description;
  nlohmann::json mean, spread;
  Aggregate(rep_metrics, mean, spread);
  doc["metrics"] = mean;
  doc["metrics_spread"] = spread;
  const bool ehpv = sc.sim.system == sim::SteeringSystem::kEhpv;
  doc["config"] = {
      {"system", ehpv ? "ehpv" : "eps"},
      {"pump_flow_lpm", sc.sim.pump_flow_lpm},
      {"oil_temperature_c", sc.sim.oil_temperature_c},
      {"tau_dt_s", ehpv ? nlohmann::json(tau) : nlohmann::json(nullptr)},
      {"tau_dt_source", !ehpv || !sc.sim.ecu.controller.dead_time_enabled
                            ? "n/a (dead-time compensation off)"
                            : (sc.tau_dt_given ? std::string("scenario")
                                               : "identified (identify deadtime --method " + ToString(sc.tau_dt_method) + ")")},
      {"hil_orifice_area_mm2", out.result.hil_orifice_area_mm2},
      {"hil_orifice_source", orifice_searched ? "searched for the peak load" : "scenario"},
      {"plant_step_s", sc.sim.plant_step_s},
      {"duration_s", sc.sim.duration_s},
      {"repetitions", reps},
  };
  if (field) {
    const auto& f = sc.sim.field;
    doc["config"]["field"] = {
        {"speed_kmh", f.speed_kmh},
        {"steering_load_n", sc.sim.load.kind == sim::LoadKind::kField
                                ? nlohmann::json(vehicle::SteeringLoadFromSpeed(f.speed_mps()))
                                : nlohmann::json(nullptr)},
        {"path", has_path ? nlohmann::json(path.length_m()) : nlohmann::json(nullptr)},
        {"tracker_law", has_path ? nlohmann::json(ecu::ToString(f.tracker.law)) : nlohmann::json(nullptr)},
        {"disturbances", f.tractor.disturbances_enabled}};
  }
  doc["run"] = {{"wall_time_s", out.result.wall_time_s},
                {"simulated_s", out.result.duration_s},
                {"frames_ch1", out.result.frames_ch1},
                {"frames_ch2", out.result.frames_ch2},
                {"valve_commands", out.result.valve_commands},
                {"malformed_frames", out.result.malformed_frames},
                {"final_ecu_state", out.result.final_ecu_state}};
  if (field) {
    doc["run"]["distance_m"] = out.result.distance_m;
    doc["run"]["gnss_fixes"] = out.result.gnss_fixes;
    doc["run"]["gnss_float_fixes"] = out.result.gnss_float_fixes;
    doc["run"]["tracker_updates"] = out.result.tracker_updates;
    doc["run"]["path_completed"] = has_path ? nlohmann::json(out.result.path_completed) : nlohmann::json(nullptr);
  }
  doc["repetitions"] = rep_docs;
  doc["notes"] =
      "Simulated on the ehsteer digital twin; every figure comes from the model (docs/plant.md). "
      "Angles are the simulated wheel-angle sensor's readings."
      + std::string(reps > 1 ? " metrics: mean over the repetitions; metrics_spread: their sample standard deviation." : "")
      + std::string(field ? " Tracking errors: the rear-axle centre's true track against the path geometry (docs/metrics.md)." : "");

  std::string path_csv;
  if (has_path) {
    path_csv = base + "-path.csv";
    guidance::WritePathCsv(path, path_csv);
  }
  auto try_plot = [&out](const std::function<void()>& draw, const std::string& path) {
    try {
      draw();
      out.plots.push_back(path);
    } catch (const std::exception& e) {
      if (!out.plot_error.empty()) out.plot_error += "; ";
      out.plot_error += e.what();
    }
  };
  if (opt.plots) {
    PlotSpec spec;
    spec.csv_path = out.csv_path;
    spec.title = sc.sim.name + (reps > 1 ? " (repetition 1)" : "");
    spec.output_path = base + ".svg";
    spec.panels.push_back({"Steered-wheel angle", "angle (deg)",
                           {{"target", 2, "x1y1", "lines"}, {"measured", 3, "x1y1", "lines"}}, ""});
    if (has_path) {
      spec.panels.push_back({"Tracking error (positive left of the path)", "m",
                             {{"true (rear-axle centre)", 19, "x1y1", "lines"},
                              {"tracker's estimate (from the GNSS frames)", 18, "x1y1", "lines"}},
                             ""});
    }
    if (ehpv) {
      spec.panels.push_back({"EHPV", "set-point (of +-250)",
                             {{"set-point", 5, "x1y1", "lines"}, {"spool", 6, "x1y2", "lines"}},
                             "spool (fraction of stroke)"});
    } else {
      spec.panels.push_back({"EPS / hydrostatic valve", "deg",
                             {{"column angle", 12, "x1y1", "lines"}, {"spool-sleeve deflection", 13, "x1y2", "lines"}},
                             "deflection (deg)"});
    }
    spec.panels.push_back({"Chamber pressures and load", "pressure (bar)",
                           {{"p_A", 7, "x1y1", "lines"}, {"p_B", 8, "x1y1", "lines"}, {"load", 10, "x1y2", "lines"}},
                           "load (N)"});
    try_plot([&] { RenderPlot(spec); }, spec.output_path);
    out.plot_path = out.plots.empty() ? "" : out.plots.front();
    if (field) {
      XYPlotSpec xy;
      xy.csv_path = out.csv_path;
      xy.title = sc.sim.name + ": overhead view (east, north)";
      xy.xlabel = "east (m)";
      xy.ylabel = "north (m)";
      xy.output_path = base + "-overhead.svg";
      if (has_path) xy.lines.push_back({"path", 2, 3, "lines lw 3 lc rgb \"#bbbbbb\"", path_csv});
      for (int i = 0; i < reps; ++i) {
        xy.lines.push_back({fmt::format("driven, repetition {}", i + 1), 15, 16, "lines", RepCsvPath(base, i)});
      }
      try_plot([&] { PlotXY(xy); }, xy.output_path);
      std::vector<std::string> labels = {"steered angle (deg)"};
      if (has_path) {
        labels.push_back("straights (cm)");
        labels.push_back("curves (cm)");
      }
      std::vector<std::string> series;
      for (int i = 0; i < reps; ++i) series.push_back(fmt::format("repetition {}", i + 1));
      std::vector<std::vector<double>> values(labels.size(), std::vector<double>(reps));
      for (int i = 0; i < reps; ++i) {
        const auto& m = rep_metrics[static_cast<std::size_t>(i)];
        values[0][static_cast<std::size_t>(i)] = MetricOrNan(m["rms_angle_error_deg"], 1.0);
        if (has_path) {
          values[1][static_cast<std::size_t>(i)] = MetricOrNan(m["rms_tracking_error_straight_m"], 100.0);
          values[2][static_cast<std::size_t>(i)] = MetricOrNan(m["rms_tracking_error_curve_m"], 100.0);
        }
      }
      const std::string bars = base + "-rms.svg";
      try_plot([&] { RenderBarChart(sc.sim.name + ": RMS errors", "RMS error", labels, series, values, bars); },
               bars);
    }
  }
  doc["outputs"] = {{"csv", out.csv_path}, {"plot", out.plot_path}, {"plots", out.plots}, {"json", out.json_path}};
  if (!path_csv.empty()) doc["outputs"]["path_csv"] = path_csv;
  if (!out.plot_error.empty()) doc["outputs"]["plot_error"] = out.plot_error;
  std::ofstream js(out.json_path);
  if (!js) throw std::runtime_error(fmt::format("cannot write {}", out.json_path));
  js << doc.dump(2) << "\n";
  out.doc = doc;
  return out;
}

}  // namespace ehsteer::experiments
