#include "experiments/runner.h"

#include <algorithm>
#include <array>
#include <cctype>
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
// (tracking_error_m, the true signed error against the path) with a path; then, in every run,
// p_ls_bar and pump_flow_lpm (the supply side, docs/plant.md). The header's names let plots find
// a column by name (CsvColumn).
std::vector<std::string> CsvColumnNames(bool field, bool tracking) {
  std::vector<std::string> names = {"time_s", "target_deg", "measured_deg", "angle_deg", "setpoint",
                                    "spool", "p_a_bar", "p_b_bar", "p_pump_bar", "load_n",
                                    "ehpv_flow_lpm", "column_deg", "deflection_deg", "motor_torque_nm"};
  if (field) names.insert(names.end(), {"x_m", "y_m", "yaw_deg", "tracker_lateral_m"});
  if (field && tracking) names.push_back("tracking_error_m");
  names.insert(names.end(), {"p_ls_bar", "pump_flow_lpm"});
  return names;
}

std::vector<std::string> WriteCsvHeader(std::ostream& out, bool field, bool tracking) {
  const std::vector<std::string> names = CsvColumnNames(field, tracking);
  for (std::size_t i = 0; i < names.size(); ++i) out << (i ? "," : "") << names[i];
  out << "\n";
  return names;
}

void WriteCsvRow(std::ostream& out, const sim::SimSeries& s, std::size_t i, bool field, const std::vector<double>& tracking_m) {
  out << fmt::format("{:.3f},{:.4f},{:.4f},{:.4f},{:.1f},{:.4f},{:.3f},{:.3f},{:.3f},{:.1f},{:.3f},{:.3f},{:.3f},{:.4f}",
                     s.t_s[i], s.target_deg[i], s.measured_deg[i], s.angle_deg[i], s.setpoint[i],
                     s.spool[i], s.p_a_bar[i], s.p_b_bar[i], s.p_pump_bar[i], s.load_n[i],
                     s.ehpv_flow_lpm[i], s.column_deg[i], s.deflection_deg[i], s.motor_torque_nm[i]);
  if (field) {
    out << fmt::format(",{:.4f},{:.4f},{:.3f},{:.4f}", s.x_m[i], s.y_m[i], s.yaw_deg[i], s.tracker_lateral_m[i]);
    if (tracking_m.size() == s.t_s.size()) out << fmt::format(",{:.4f}", tracking_m[i]);
  }
  out << fmt::format(",{:.3f},{:.3f}", s.p_ls_bar[i], s.pump_flow_lpm[i]);
  out << "\n";
}

std::vector<std::string> WriteCsv(const std::string& path, const sim::SimSeries& s,
                                  const std::vector<double>& tracking_m) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path));
  const bool field = s.x_m.size() == s.t_s.size() && !s.x_m.empty();
  const auto names = WriteCsvHeader(out, field, field && tracking_m.size() == s.t_s.size());
  for (std::size_t i = 0; i < s.t_s.size(); ++i) WriteCsvRow(out, s, i, field, tracking_m);
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("error writing {}", path));
  return names;
}

// 1-based position of a named CSV column (plots address gnuplot columns by number).
int CsvColumn(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i) + 1;
  }
  throw std::logic_error("no CSV column " + name);
}

// A signal that turned non-finite means the model diverged: say which, when, and where to look.
void RequireFiniteRun(const char* column, const std::vector<double>& t, const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw std::runtime_error(fmt::format(
          "the simulation diverged: {} = {} at t = {:.3f} s (check the plant keys: cylinder, oil, ehpv, "
          "hydrostatic)",
          column, v[i], i < t.size() ? t[i] : std::nan("")));
    }
  }
}

}  // namespace

double ResolveDeadTime(Scenario& s) {
  if (!s.tau_dt_given && s.sim.system == sim::SteeringSystem::kEhpv &&
      s.sim.ecu.controller.dead_time) {
    s.sim.ecu.controller.tau_dt_s = IdentifyDeadTime(s.sim, s.tau_dt_method);
  }
  return s.sim.ecu.controller.tau_dt_s;
}

double ResolveLoadOrifice(Scenario& s) {
  auto& load = s.sim.load;
  if (load.kind != sim::LoadKind::kHil || load.orifice_area_mm2 > 0.0 || load.peak_load_n <= 0.0) {
    return load.orifice_area_mm2;
  }
  // SYSTEM.md 4.4: the orifice law turns the commanded sine's own peak piston speed into the
  // peak load; no run, no search on transient spikes.
  load.orifice_area_mm2 = sim::HilOrificeAreaM2(s.sim) * 1e6;
  return load.orifice_area_mm2;
}

std::string OutputStem(const std::string& name) {
  constexpr std::size_t kMaxStemBytes = 100;
  std::string stem;
  for (const char c : name.substr(0, kMaxStemBytes)) {
    const bool safe = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '+';
    stem += safe && static_cast<unsigned char>(c) < 0x80 ? c : '_';
  }
  if (stem.empty()) return "unnamed";
  if (stem.front() == '.') stem.front() = '_';
  return stem;
}

double MetricOrNan(const nlohmann::json& v, double k) {
  return v.is_number() ? k * v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json ComputeMetrics(const Scenario& sc, const sim::SimResult& r, const guidance::Path* given_path) {
  return ComputeMetricsOf(sc, r, r.series, nullptr, given_path);
}

nlohmann::json ComputeMetricsOf(const Scenario& sc, const sim::SimResult& r, const sim::SimSeries& s,
                                const StreamedMetrics* streamed, const guidance::Path* given_path) {
  if (!streamed) RequireFiniteRun("load_n", s.t_s, s.load_n);
  if (!streamed) RequireFiniteRun("measured_deg", s.t_s, s.measured_deg);
  const auto& target = sc.sim.target;
  // With a path the tracker sets the target: the test-signal metrics do not apply.
  const bool tracking = sc.sim.field.enabled && sc.sim.field.path.kind != sim::PathKind::kNone;
  // A plant whose target comes from another process (`ehsteer plant --no-tracker`) logs it as NaN.
  const bool have_target = streamed ? streamed->have_target
                                    : std::all_of(s.target_deg.begin(), s.target_deg.end(), [](double v) { return std::isfinite(v); });
  const bool step = have_target && !tracking && target.kind == sim::TargetKind::kStep;
  const bool sine = have_target && !tracking && target.kind == sim::TargetKind::kSine;
  nlohmann::json m;
  const double window = step ? target.start_s : sc.metrics_start_s;
  const std::size_t i0 = FirstIndexAtOrAfter(s.t_s, window);
  if (streamed) {
    m["rms_angle_error_deg"] = have_target && streamed->rms_samples > 0
                                   ? nlohmann::json(std::sqrt(streamed->rms_sum_sq / static_cast<double>(streamed->rms_samples)))
                                   : nlohmann::json(nullptr);
  } else {
    m["rms_angle_error_deg"] = have_target ? nlohmann::json(RmsError(s.target_deg, s.measured_deg, i0)) : nlohmann::json(nullptr);
  }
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
  m["peak_load_n"] = streamed ? streamed->peak_load_n : PeakAbs(s.load_n);
  if (streamed) {
    m["p95_load_n"] = Opt(streamed->p95_load_n);
  } else {
    m["p95_load_n"] = s.load_n.size() > i0
                          ? nlohmann::json(PercentileAbs(std::span<const double>(s.load_n).subspan(i0), 95.0))
                          : nlohmann::json(nullptr);
  }
  // Field tests with a path: tracking error of the rear-axle centre against the path geometry.
  m["rms_tracking_error_straight_m"] = nullptr;
  m["rms_tracking_error_curve_m"] = nullptr;
  if (sc.sim.field.enabled && sc.sim.field.path.kind != sim::PathKind::kNone && s.x_m.size() > i0) {
    const auto built = given_path ? nullptr : sim::ReferencePath(sc.sim.field);
    const guidance::Path& path = given_path ? *given_path : *built;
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

// Rows of a run without a path as they come (sim::SeriesSink): each one to the CSV, a decimated
// copy to the plot CSV, into the streamed metrics (RMS error from the metrics window, peak load),
// and into `kept` only the columns the test's other metrics read (step: time, target, measured,
// pressures; sine: time, target, measured; constant target: none). Memory stays flat for a
// constant target; a step or sine keeps 24-40 bytes a row.
class RunStream final : public sim::SeriesSink {
 public:
  RunStream(const std::string& csv_path, const std::string& plot_csv_path, std::size_t bucket_rows,
            double metrics_from_s, bool keep_pressures, bool keep_signals)
      : csv_path_(csv_path), plot_path_(plot_csv_path), bucket_rows_(bucket_rows), from_s_(metrics_from_s),
        keep_pressures_(keep_pressures), keep_signals_(keep_signals) {
    csv_.open(csv_path);
    if (!csv_) throw std::runtime_error(fmt::format("cannot write {}", csv_path));
    WriteCsvHeader(csv_, false, false);
    if (!plot_path_.empty()) {
      plot_.open(plot_path_);
      if (!plot_) throw std::runtime_error(fmt::format("cannot write {}", plot_path_));
      WriteCsvHeader(plot_, false, false);
      bucket_.Reserve(bucket_rows_, false);
    }
  }

  void OnRows(const sim::SimSeries& rows) override {
    for (std::size_t i = 0; i < rows.t_s.size(); ++i) {
      const double t = rows.t_s[i];
      WriteCsvRow(csv_, rows, i, false, {});
      if (!std::isfinite(rows.target_deg[i])) streamed_.have_target = false;
      if (!std::isfinite(rows.load_n[i]) || !std::isfinite(rows.measured_deg[i])) {
        if (diverged_.empty()) {
          diverged_ = fmt::format("the simulation diverged: {} = {} at t = {:.3f} s (check the plant keys: "
                                  "cylinder, oil, ehpv, hydrostatic)",
                                  std::isfinite(rows.load_n[i]) ? "measured_deg" : "load_n",
                                  std::isfinite(rows.load_n[i]) ? rows.measured_deg[i] : rows.load_n[i], t);
        }
      } else {
        streamed_.peak_load_n = std::max(streamed_.peak_load_n, std::abs(rows.load_n[i]));
      }
      if (t >= from_s_) {
        const double e = rows.target_deg[i] - rows.measured_deg[i];
        streamed_.rms_sum_sq += e * e;
        ++streamed_.rms_samples;
        window_loads_n_.push_back(rows.load_n[i]);  // for the 95th percentile (8 bytes a row)
      }
      if (keep_signals_) {
        kept_.t_s.push_back(t);
        kept_.target_deg.push_back(rows.target_deg[i]);
        kept_.measured_deg.push_back(rows.measured_deg[i]);
        if (keep_pressures_) {
          kept_.p_a_bar.push_back(rows.p_a_bar[i]);
          kept_.p_b_bar.push_back(rows.p_b_bar[i]);
        }
      }
      if (!plot_path_.empty()) AddToBucket(rows, i);
    }
  }

  /// Ends the files; throws std::runtime_error on a write error or a diverged run.
  void Finish() {
    if (!window_loads_n_.empty()) streamed_.p95_load_n = PercentileAbs(window_loads_n_, 95.0);
    if (!plot_path_.empty()) FlushBucket();
    csv_.flush();
    if (!csv_) throw std::runtime_error(fmt::format("error writing {}", csv_path_));
    if (!plot_path_.empty()) {
      plot_.flush();
      if (!plot_) throw std::runtime_error(fmt::format("error writing {}", plot_path_));
    }
    if (!diverged_.empty()) throw std::runtime_error(diverged_);
  }

  const StreamedMetrics& streamed() const { return streamed_; }
  const sim::SimSeries& kept() const { return kept_; }

 private:
  // The plot's rows: per bucket of bucket_rows_ rows, the per-column minimum at the bucket's
  // first time and the maximum at its last (an envelope: peaks stay visible).
  void AddToBucket(const sim::SimSeries& rows, std::size_t i) {
    auto cols = Columns(bucket_);
    auto in = Columns(const_cast<sim::SimSeries&>(rows));
    for (std::size_t c = 0; c < cols.size(); ++c) cols[c]->push_back((*in[c])[i]);
    if (bucket_.t_s.size() >= bucket_rows_) FlushBucket();
  }
  void FlushBucket() {
    if (bucket_.t_s.empty()) return;
    sim::SimSeries two;
    auto cols = Columns(bucket_);
    auto out = Columns(two);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const auto [lo, hi] = std::minmax_element(cols[c]->begin(), cols[c]->end());
      out[c]->push_back(*lo);
      out[c]->push_back(*hi);
    }
    two.t_s = {bucket_.t_s.front(), bucket_.t_s.back()};
    for (std::size_t r = 0; r < 2; ++r) WriteCsvRow(plot_, two, r, false, {});
    bucket_.Clear();
  }
  static std::array<std::vector<double>*, 16> Columns(sim::SimSeries& s) {
    return {&s.t_s, &s.target_deg, &s.measured_deg, &s.angle_deg, &s.setpoint, &s.spool, &s.p_a_bar,
            &s.p_b_bar, &s.p_pump_bar, &s.load_n, &s.ehpv_flow_lpm, &s.column_deg, &s.deflection_deg,
            &s.motor_torque_nm, &s.p_ls_bar, &s.pump_flow_lpm};
  }

  std::string csv_path_;
  std::string plot_path_;
  std::size_t bucket_rows_;
  double from_s_;
  bool keep_pressures_;
  bool keep_signals_;
  std::ofstream csv_;
  std::ofstream plot_;
  sim::SimSeries bucket_;
  sim::SimSeries kept_;
  std::vector<double> window_loads_n_;
  StreamedMetrics streamed_;
  std::string diverged_;
};

/// Rows above which the plot draws a decimated copy of the CSV (<name>-plot.csv).
constexpr std::size_t kMaxPlotRows = 20000;


}  // namespace

RunOutput RunScenario(Scenario sc, const RunOptions& opt) {
  RunOutput out;
  const double tau = ResolveDeadTime(sc);
  const bool orifice_sized = sc.sim.load.kind == sim::LoadKind::kHil &&
                                sc.sim.load.orifice_area_mm2 <= 0.0 && sc.sim.load.peak_load_n > 0.0;
  ResolveLoadOrifice(sc);
  std::filesystem::create_directories(opt.out_dir);
  const std::string base = (std::filesystem::path(opt.out_dir) / OutputStem(sc.sim.name)).string();
  const int reps = sc.repetitions;
  const bool field = sc.sim.field.enabled;
  const bool has_path = field && sc.sim.field.path.kind != sim::PathKind::kNone;
  const auto reference = has_path ? sim::ReferencePath(sc.sim.field) : nullptr;  // read at load
  const guidance::Path empty_path;
  const guidance::Path& path = reference ? *reference : empty_path;

  std::vector<nlohmann::json> rep_metrics;
  std::vector<std::string> columns;  // of the first repetition's CSV, which the plots read
  std::string plot_csv;  // a decimated copy of the first repetition's CSV for long runs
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
    const std::string csv = RepCsvPath(base, i);
    sim::SimResult r;
    if (field) {
      // Field runs end at the path's end (minutes): kept whole, the tracking error needs the track.
      r = sim::RunSimulation(cfg, progress);
      std::vector<double> tracking;  // the true signed error of every sample, for the CSV and plot
      if (has_path && !r.series.x_m.empty()) {
        tracking = guidance::ComputeTrackingError(path, r.series.x_m, r.series.y_m).errors_m;
      }
      const auto names = WriteCsv(csv, r.series, tracking);
      if (i == 0) columns = names;
      rep_metrics.push_back(ComputeMetrics(sc, r, has_path ? &path : nullptr));
    } else {
      const auto kind = sc.sim.target.kind;
      const bool step = kind == sim::TargetKind::kStep;
      const double from_s = step ? sc.sim.target.start_s : sc.metrics_start_s;
      const std::size_t rows = static_cast<std::size_t>(cfg.duration_s / cfg.log_period_s) + 2;
      const bool decimate = i == 0 && opt.plots && rows > kMaxPlotRows;
      if (decimate) plot_csv = base + "-plot.csv";
      RunStream stream(csv, decimate ? plot_csv : "", (rows + kMaxPlotRows / 2 - 1) / (kMaxPlotRows / 2), from_s,
                       step, kind == sim::TargetKind::kStep || kind == sim::TargetKind::kSine);
      r = sim::RunSimulation(cfg, progress, &stream);
      stream.Finish();
      if (i == 0) columns = CsvColumnNames(false, false);
      rep_metrics.push_back(ComputeMetricsOf(sc, r, stream.kept(), &stream.streamed(), nullptr));
    }
    simulated_before += r.duration_s;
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
      {"oil_temperature_c", sc.sim.plant.oil.temperature_c},
      {"tau_dt_s", ehpv ? nlohmann::json(tau) : nlohmann::json(nullptr)},
      {"tau_dt_source", !ehpv || !sc.sim.ecu.controller.dead_time
                            ? "n/a (dead-time compensation off)"
                            : (sc.tau_dt_given ? std::string("scenario")
                                               : "identified (identify deadtime --method " + ToString(sc.tau_dt_method) + ")")},
      {"hil_orifice_area_mm2", out.result.hil_orifice_area_mm2},
      {"hil_orifice_source", orifice_sized ? "sized from the sine's peak piston speed (SYSTEM.md 4.4)" : "scenario"},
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
        {"disturbances", f.tractor.disturbances}};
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
    spec.csv_path = plot_csv.empty() ? out.csv_path : plot_csv;
    spec.title = sc.sim.name + (reps > 1 ? " (repetition 1)" : "") +
                 (plot_csv.empty() ? "" : " (decimated: min and max of each bucket of samples)");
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
    if (ehpv) {
      spec.panels.push_back({"Supply: PVP and meter-in", "pressure (bar)",
                             {{"pump pressure", CsvColumn(columns, "p_pump_bar"), "x1y1", "lines"},
                              {"load-sensing pressure", CsvColumn(columns, "p_ls_bar"), "x1y1", "lines"},
                              {"meter-in flow", CsvColumn(columns, "ehpv_flow_lpm"), "x1y2", "lines"}},
                             "flow (L/min)"});
    }
    try_plot([&] { RenderPlot(spec); }, spec.output_path);
    out.plot_path = out.plots.empty() ? "" : out.plots.front();
    if (field) {
      XYPlotSpec xy;
      xy.csv_path = out.csv_path;
      xy.title = sc.sim.name + ": overhead view (east, north)";
      xy.xlabel = "east (m)";
      xy.ylabel = "north (m)";
      xy.output_path = base + "-overhead.svg";
      if (has_path) xy.lines.push_back({"path", 2, 3, "lines lw 3 lc rgb '#bbbbbb'", path_csv});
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
  if (!plot_csv.empty()) doc["outputs"]["plot_csv"] = plot_csv;
  if (!out.plot_error.empty()) doc["outputs"]["plot_error"] = out.plot_error;
  std::ofstream js(out.json_path);
  if (!js) throw std::runtime_error(fmt::format("cannot write {}", out.json_path));
  js << doc.dump(2) << "\n";
  out.doc = doc;
  return out;
}

}  // namespace ehsteer::experiments
