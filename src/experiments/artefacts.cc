#include "experiments/artefacts.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>

#include <fmt/format.h>

#include "experiments/identify.h"
#include "experiments/metrics.h"
#include "experiments/plot.h"

namespace ehsteer::experiments {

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

std::vector<std::string> CsvColumnNames(bool field, bool tracking) {
  std::vector<std::string> names = {"time_s", "target_deg", "measured_deg", "angle_deg", "setpoint",
                                    "spool", "p_a_bar", "p_b_bar", "p_pump_bar", "load_n",
                                    "ehpv_flow_lpm", "column_deg", "deflection_deg", "motor_torque_nm"};
  if (field) names.insert(names.end(), {"x_m", "y_m", "yaw_deg", "tracker_lateral_m"});
  if (field && tracking) names.push_back("tracking_error_m");
  names.insert(names.end(), {"p_ls_bar", "pump_flow_lpm"});
  return names;
}

std::string RepetitionCsvPath(const std::string& base, int i) {
  return i == 0 ? base + ".csv" : fmt::format("{}-rep{}.csv", base, i + 1);
}

namespace {

void WriteCsvHeader(std::ostream& out, bool field, bool tracking) {
  const std::vector<std::string> names = CsvColumnNames(field, tracking);
  for (std::size_t i = 0; i < names.size(); ++i) out << (i ? "," : "") << names[i];
  out << "\n";
}

// The widest value: "-" and 309 integer digits, the point and at most 4 decimals; a row holds
// at most 21 values, their commas and the line end.
constexpr std::size_t kMaxValueChars = 1 + 309 + 1 + 4;
constexpr std::size_t kMaxRowChars = 21 * (kMaxValueChars + 1) + 1;
constexpr std::size_t kCsvBufferChars = 64 * 1024;

std::array<std::vector<double>*, 16> Columns(sim::SimSeries& s) {
  return {&s.t_s, &s.target_deg, &s.measured_deg, &s.angle_deg, &s.setpoint, &s.spool, &s.p_a_bar,
          &s.p_b_bar, &s.p_pump_bar, &s.load_n, &s.ehpv_flow_lpm, &s.column_deg, &s.deflection_deg,
          &s.motor_torque_nm, &s.p_ls_bar, &s.pump_flow_lpm};
}

}  // namespace

CsvRowWriter::CsvRowWriter(std::ostream& out) : out_(out), buffer_(kCsvBufferChars + kMaxRowChars) {}

// Fast path: |v| 10^d below 2^40 is computed with an error under 2^-13 (relative 2^-53), so
// rounding it to the nearest integer gives the correctly rounded result whenever its fraction is
// more than 2^-12 away from one half; the digits then are that integer's, the point put in.
// Anything else (near a tie, large, not finite) goes to std::to_chars, which rounds exactly.
void CsvRowWriter::Fixed(double value, int decimals) {
  static constexpr std::array<double, 5> kScale = {1.0, 10.0, 100.0, 1000.0, 10000.0};
  char* out = buffer_.data() + used_;
  if (decimals >= 0 && decimals < static_cast<int>(kScale.size())) {
    const double scaled = std::abs(value) * kScale[static_cast<std::size_t>(decimals)];
    if (scaled < 0x1p40) {  // false for NaN
      const double whole = std::floor(scaled);
      const double fraction = scaled - whole;  // exact
      if (std::abs(fraction - 0.5) > 0x1p-12) {
        auto n = static_cast<std::uint64_t>(whole) + (fraction > 0.5 ? 1U : 0U);
        std::array<char, 24> digits{};
        int count = 0;
        do {
          digits[static_cast<std::size_t>(count++)] = static_cast<char>('0' + n % 10);
          n /= 10;
        } while (n != 0 || count <= decimals);
        if (std::signbit(value)) *out++ = '-';
        for (int k = count - 1; k >= 0; --k) {
          *out++ = digits[static_cast<std::size_t>(k)];
          if (k == decimals && k > 0) *out++ = '.';
        }
        used_ = static_cast<std::size_t>(out - buffer_.data());
        return;
      }
    }
  }
  const auto r = std::to_chars(out, buffer_.data() + buffer_.size(), value, std::chars_format::fixed, decimals);
  // Row() leaves kMaxRowChars free before each row, more than any row can take.
  if (r.ec != std::errc{}) throw std::logic_error("CsvRowWriter: a value did not fit the row's space");
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
}

void CsvRowWriter::Row(const sim::SimSeries& s, std::size_t i, bool field, const std::vector<double>& tracking_m) {
  if (buffer_.size() - used_ < kMaxRowChars) Flush();
  auto value = [this](double v, int decimals) {
    Fixed(v, decimals);
    buffer_[used_++] = ',';
  };
  value(s.t_s[i], 3);
  value(s.target_deg[i], 4);
  value(s.measured_deg[i], 4);
  value(s.angle_deg[i], 4);
  value(s.setpoint[i], 1);
  value(s.spool[i], 4);
  value(s.p_a_bar[i], 3);
  value(s.p_b_bar[i], 3);
  value(s.p_pump_bar[i], 3);
  value(s.load_n[i], 1);
  value(s.ehpv_flow_lpm[i], 3);
  value(s.column_deg[i], 3);
  value(s.deflection_deg[i], 3);
  value(s.motor_torque_nm[i], 4);
  if (field) {
    value(s.x_m[i], 4);
    value(s.y_m[i], 4);
    value(s.yaw_deg[i], 3);
    value(s.tracker_lateral_m[i], 4);
    if (tracking_m.size() == s.t_s.size()) value(tracking_m[i], 4);
  }
  value(s.p_ls_bar[i], 3);
  Fixed(s.pump_flow_lpm[i], 3);
  buffer_[used_++] = '\n';
}

void CsvRowWriter::Flush() {
  if (used_ > 0) out_.write(buffer_.data(), static_cast<std::streamsize>(used_));
  used_ = 0;
}

void WriteRunCsv(const std::string& path, const sim::SimSeries& s, const std::vector<double>& tracking_m) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path));
  const bool field = s.x_m.size() == s.t_s.size() && !s.x_m.empty();
  WriteCsvHeader(out, field, field && tracking_m.size() == s.t_s.size());
  CsvRowWriter rows(out);
  for (std::size_t i = 0; i < s.t_s.size(); ++i) rows.Row(s, i, field, tracking_m);
  rows.Flush();
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("error writing {}", path));
}

void WriteDecimatedRunCsv(const std::string& path, const sim::SimSeries& s, const std::vector<double>& tracking_m,
                          std::size_t bucket_rows) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path));
  const bool field = s.x_m.size() == s.t_s.size() && !s.x_m.empty();
  const bool tracking = field && tracking_m.size() == s.t_s.size();
  WriteCsvHeader(out, field, tracking);
  CsvRowWriter rows(out);
  sim::SimSeries& in = const_cast<sim::SimSeries&>(s);  // Columns() only reads here
  auto cols = Columns(in);
  std::vector<const std::vector<double>*> all(cols.begin(), cols.end());
  if (field) all.insert(all.end(), {&s.x_m, &s.y_m, &s.yaw_deg, &s.tracker_lateral_m});
  sim::SimSeries two;
  auto out_cols = Columns(two);
  std::vector<std::vector<double>*> two_all(out_cols.begin(), out_cols.end());
  if (field) two_all.insert(two_all.end(), {&two.x_m, &two.y_m, &two.yaw_deg, &two.tracker_lateral_m});
  std::vector<double> two_tracking;
  const std::size_t n = s.t_s.size();
  const std::size_t b = std::max<std::size_t>(1, bucket_rows);
  for (std::size_t first = 0; first < n; first += b) {
    const std::size_t last = std::min(n, first + b);  // one past
    for (std::size_t c = 0; c < all.size(); ++c) {
      const auto [lo, hi] = std::minmax_element(all[c]->begin() + static_cast<std::ptrdiff_t>(first),
                                                all[c]->begin() + static_cast<std::ptrdiff_t>(last));
      *two_all[c] = {*lo, *hi};
    }
    two.t_s = {s.t_s[first], s.t_s[last - 1]};
    if (tracking) {
      const auto [lo, hi] = std::minmax_element(tracking_m.begin() + static_cast<std::ptrdiff_t>(first),
                                                tracking_m.begin() + static_cast<std::ptrdiff_t>(last));
      two_tracking = {*lo, *hi};
    } else {
      two_tracking.clear();
    }
    for (std::size_t r = 0; r < 2; ++r) rows.Row(two, r, field, two_tracking);
  }
  rows.Flush();
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("error writing {}", path));
}

RunStream::RunStream(const std::string& csv_path, const std::string& plot_csv_path, std::size_t bucket_rows,
                     double metrics_from_s, bool keep_pressures, bool keep_signals)
    : csv_path_(csv_path), plot_path_(plot_csv_path), bucket_rows_(bucket_rows), from_s_(metrics_from_s),
      keep_pressures_(keep_pressures), keep_signals_(keep_signals), csv_rows_(csv_), plot_rows_(plot_) {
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

void RunStream::OnRows(const sim::SimSeries& rows) {
  for (std::size_t i = 0; i < rows.t_s.size(); ++i) {
    const double t = rows.t_s[i];
    csv_rows_.Row(rows, i, false, {});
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

void RunStream::Finish() {
  if (!window_loads_n_.empty()) streamed_.p95_load_n = PercentileAbs(window_loads_n_, 95.0);
  if (!plot_path_.empty()) FlushBucket();
  csv_rows_.Flush();
  plot_rows_.Flush();
  csv_.flush();
  if (!csv_) throw std::runtime_error(fmt::format("error writing {}", csv_path_));
  if (!plot_path_.empty()) {
    plot_.flush();
    if (!plot_) throw std::runtime_error(fmt::format("error writing {}", plot_path_));
  }
  if (!diverged_.empty()) throw std::runtime_error(diverged_);
}

// The plot's rows: per bucket of bucket_rows_ rows, the per-column minimum at the bucket's
// first time and the maximum at its last (an envelope: peaks stay visible).
void RunStream::AddToBucket(const sim::SimSeries& rows, std::size_t i) {
  auto cols = Columns(bucket_);
  auto in = Columns(const_cast<sim::SimSeries&>(rows));
  for (std::size_t c = 0; c < cols.size(); ++c) cols[c]->push_back((*in[c])[i]);
  if (bucket_.t_s.size() >= bucket_rows_) FlushBucket();
}

void RunStream::FlushBucket() {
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
  for (std::size_t r = 0; r < 2; ++r) plot_rows_.Row(two, r, false, {});
  bucket_.Clear();
}

nlohmann::json RepetitionDocument(int index, const sim::SimConfig& cfg, const std::string& csv_path,
                                  const sim::SimResult& r, bool has_path, const nlohmann::json& metrics) {
  return {{"repetition", index + 1},
          {"sensor_seed", cfg.plant.sensor.seed},
          {"csv", csv_path},
          {"simulated_s", r.duration_s},
          {"wall_time_s", r.wall_time_s},
          {"path_completed", has_path ? nlohmann::json(r.path_completed) : nlohmann::json(nullptr)},
          {"controller_impulses", r.controller_impulses},
          {"metrics", metrics}};
}

nlohmann::json RunDocument(const Scenario& sc, const RunCalibration& cal, const sim::SimResult& first,
                           const std::vector<nlohmann::json>& rep_metrics, const nlohmann::json& rep_docs,
                           const guidance::Path* path) {
  const int reps = sc.repetitions;
  const bool field = sc.sim.field.enabled;
  const bool has_path = path != nullptr;
  nlohmann::json doc;
  doc["scenario"] = sc.sim.name;
  doc["file"] = sc.path;
  doc["description"] = sc.description;
  nlohmann::json mean, spread;
  AggregateRepetitions(rep_metrics, mean, spread);
  doc["metrics"] = mean;
  doc["metrics_spread"] = spread;
  const bool ehpv = sc.sim.system == sim::SteeringSystem::kEhpv;
  doc["config"] = {
      {"system", ehpv ? "ehpv" : "eps"},
      {"pump_flow_lpm", sc.sim.pump_flow_lpm},
      {"oil_temperature_c", sc.sim.plant.oil.temperature_c},
      {"tau_dt_s", ehpv ? nlohmann::json(cal.tau_dt_s) : nlohmann::json(nullptr)},
      {"tau_dt_source", !ehpv || !sc.sim.ecu.controller.dead_time
                            ? "n/a (dead-time compensation off)"
                            : (sc.tau_dt_given ? std::string("scenario")
                                               : "identified (identify deadtime --method " + ToString(sc.tau_dt_method) + ")")},
      {"hil_orifice_area_mm2", first.hil_orifice_area_mm2},
      {"hil_orifice_source", cal.orifice_sized ? "sized from the sine's peak piston speed (docs/system.md 4.4)" : "scenario"},
      {"plant_step_s", sc.sim.plant_step_s},
      {"duration_s", sc.sim.duration_s},
      {"repetitions", reps},
  };
  if (field) {
    const auto& f = sc.sim.field;
    doc["config"]["field"] = {
        {"speed_kmh", f.speed_kmh},
        {"steering_load_n", sc.sim.load.kind == sim::LoadKind::kField
                                ? nlohmann::json(vehicle::SteeringLoadFromSpeed(f.speed_m_s()))
                                : nlohmann::json(nullptr)},
        {"path", has_path ? nlohmann::json(path->length_m()) : nlohmann::json(nullptr)},
        {"tracker_law", has_path ? nlohmann::json(ecu::ToString(f.tracker.law)) : nlohmann::json(nullptr)},
        {"disturbances", f.tractor.disturbances}};
  }
  doc["run"] = {{"wall_time_s", first.wall_time_s},
                {"simulated_s", first.duration_s},
                {"frames_ch1", first.frames_ch1},
                {"frames_ch2", first.frames_ch2},
                {"valve_commands", first.valve_commands},
                {"malformed_frames", first.malformed_frames},
                {"final_ecu_state", first.final_ecu_state}};
  if (field) {
    doc["run"]["distance_m"] = first.distance_m;
    doc["run"]["gnss_fixes"] = first.gnss_fixes;
    doc["run"]["gnss_float_fixes"] = first.gnss_float_fixes;
    doc["run"]["tracker_updates"] = first.tracker_updates;
    doc["run"]["path_completed"] = has_path ? nlohmann::json(first.path_completed) : nlohmann::json(nullptr);
  }
  doc["repetitions"] = rep_docs;
  doc["notes"] =
      "Simulated on the ehsteer digital twin; every figure comes from the model (docs/plant.md). "
      "Angles are the simulated wheel-angle sensor's readings."
      + std::string(reps > 1 ? " metrics: mean over the repetitions; metrics_spread: their sample standard deviation." : "")
      + std::string(field ? " Tracking errors: the rear-axle centre's true track against the path geometry (docs/metrics.md)." : "");
  return doc;
}

DrawnPlots DrawRunPlots(const Scenario& sc, const RunFiles& files, const std::vector<nlohmann::json>& rep_metrics,
                        bool has_path) {
  DrawnPlots drawn;
  const int reps = sc.repetitions;
  const bool field = sc.sim.field.enabled;
  const bool ehpv = sc.sim.system == sim::SteeringSystem::kEhpv;
  const std::string& base = files.base;
  auto try_plot = [&drawn](const std::function<void()>& draw, const std::string& path) {
    try {
      draw();
      drawn.plots.push_back(path);
    } catch (const std::exception& e) {
      if (!drawn.error.empty()) drawn.error += "; ";
      drawn.error += e.what();
    }
  };
  PlotSpec spec;
  spec.csv_path = files.plot_csv_path.empty() ? files.csv_path : files.plot_csv_path;
  spec.title = sc.sim.name + (reps > 1 ? " (repetition 1)" : "") +
               (files.plot_csv_path.empty() ? "" : " (decimated: min and max of each bucket of samples)");
  spec.output_path = base + ".svg";
  spec.panels.push_back({"Steered-wheel angle", "angle (deg)",
                         {{"target", "target_deg", "x1y1", "lines"}, {"measured", "measured_deg", "x1y1", "lines"}},
                         ""});
  if (has_path) {
    spec.panels.push_back({"Tracking error (positive left of the path)", "m",
                           {{"true (rear-axle centre)", "tracking_error_m", "x1y1", "lines"},
                            {"tracker's estimate (from the GNSS frames)", "tracker_lateral_m", "x1y1", "lines"}},
                           ""});
  }
  if (ehpv) {
    spec.panels.push_back({"EHPV", "set-point (of +-250)",
                           {{"set-point", "setpoint", "x1y1", "lines"}, {"spool", "spool", "x1y2", "lines"}},
                           "spool (fraction of stroke)"});
  } else {
    spec.panels.push_back({"EPS / hydrostatic valve", "deg",
                           {{"column angle", "column_deg", "x1y1", "lines"},
                            {"spool-sleeve deflection", "deflection_deg", "x1y2", "lines"}},
                           "deflection (deg)"});
  }
  spec.panels.push_back({"Chamber pressures and load", "pressure (bar)",
                         {{"p_A", "p_a_bar", "x1y1", "lines"},
                          {"p_B", "p_b_bar", "x1y1", "lines"},
                          {"load", "load_n", "x1y2", "lines"}},
                         "load (N)"});
  if (ehpv) {
    spec.panels.push_back({"Supply: PVP and meter-in", "pressure (bar)",
                           {{"pump pressure", "p_pump_bar", "x1y1", "lines"},
                            {"load-sensing pressure", "p_ls_bar", "x1y1", "lines"},
                            {"meter-in flow", "ehpv_flow_lpm", "x1y2", "lines"}},
                           "flow (L/min)"});
  }
  try_plot([&] { RenderPlot(spec); }, spec.output_path);
  if (!drawn.plots.empty()) drawn.time_history = drawn.plots.front();
  if (!field) return drawn;
  XYPlotSpec xy;
  xy.csv_path = files.csv_path;
  xy.title = sc.sim.name + ": overhead view (east, north)";
  xy.xlabel = "east (m)";
  xy.ylabel = "north (m)";
  xy.output_path = base + "-overhead.svg";
  if (has_path) xy.lines.push_back({"path", "x_m", "y_m", "lines lw 3 lc rgb '#bbbbbb'", files.path_csv_path});
  for (int i = 0; i < reps; ++i) {
    xy.lines.push_back({fmt::format("driven, repetition {}", i + 1), "x_m", "y_m", "lines", RepetitionCsvPath(base, i)});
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
  try_plot([&] { RenderBarChart(sc.sim.name + ": RMS errors", "RMS error", labels, series, values, bars); }, bars);
  return drawn;
}

void WriteJsonFile(const std::string& path, const nlohmann::json& doc) {
  std::ofstream js(path);
  if (!js) throw std::runtime_error(fmt::format("cannot write {}", path));
  js << doc.dump(2) << "\n";
  js.flush();
  if (!js) throw std::runtime_error(fmt::format("error writing {}", path));
}

}  // namespace ehsteer::experiments
