// The files a scenario's runs leave behind (the last part of RunScenario, experiments/runner.h):
// the time-series CSV of each repetition, a decimated copy for plotting long runs, the reference
// path's CSV, the plots (gnuplot SVG, experiments/plot.h) and the JSON document.
//
// CSV columns, by name in the header row (the plots address them by these names):
//   time_s, target_deg, measured_deg, angle_deg, setpoint, spool, p_a_bar, p_b_bar, p_pump_bar,
//   load_n, ehpv_flow_lpm, column_deg, deflection_deg, motor_torque_nm; in field tests then
//   x_m, y_m, yaw_deg, tracker_lateral_m, and with a path tracking_error_m (the true signed
//   error against the path); then in every run p_ls_bar, pump_flow_lpm (the supply side).
// Decimation (runs of more than kMaxPlotRows rows): per bucket of b rows, the per-column minimum
// at the bucket's first time and the maximum at its last (an envelope: peaks stay visible).
// Number text: every value fixed-point with its column's decimals (time_s 3, angles 4, setpoint
// 1, pressures 3, load 1, ...), written with std::to_chars into one reused buffer (no allocation
// per row or value); the bytes are those of fmt's "{:.Nf}" (correctly rounded, "nan", "-0.000").
// Errors: std::runtime_error naming the file when one cannot be written; a plot that gnuplot
// cannot draw is reported in DrawnPlots::error, not thrown.
#pragma once

#include <cstddef>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/run_metrics.h"
#include "experiments/scenario.h"
#include "guidance/path.h"
#include "sim/hil_simulation.h"

namespace ehsteer::experiments {

/// The file-name stem of a run's outputs: `name` with every byte outside [A-Za-z0-9._+-]
/// (slashes, NUL, spaces, control and non-ASCII bytes) replaced by '_', a leading '.' by '_'
/// ("..", ".hidden"), at most 100 bytes, "unnamed" when empty. It never holds a '/' or
/// names "." or "..", so <out_dir>/<stem>.* stays inside out_dir whatever the scenario's name.
std::string OutputStem(const std::string& name);
/// <base>.csv for the first repetition (index 0), <base>-rep<index + 1>.csv for the others.
std::string RepetitionCsvPath(const std::string& base, int index);
/// The CSV's column names (above) of a run with a field / a path.
std::vector<std::string> CsvColumnNames(bool field, bool tracking);
/// Writes a whole run's rows; `tracking_m` (one a row, or empty) is the tracking_error_m column.
void WriteRunCsv(const std::string& path, const sim::SimSeries& series, const std::vector<double>& tracking_m);
/// The decimated copy of a whole run (field runs, kept in memory) for its time-history plot: per
/// bucket of `bucket_rows` rows the per-column minimum at the bucket's first time and the maximum at
/// its last, as RunStream writes it for the other runs, field and tracking columns included.
void WriteDecimatedRunCsv(const std::string& path, const sim::SimSeries& series, const std::vector<double>& tracking_m,
                          std::size_t bucket_rows);

/// The CSV rows' text (columns above), appended to one buffer that goes to `out` when it is
/// nearly full and on Flush(); the buffer is allocated once, when the writer is made.
class CsvRowWriter {
 public:
  explicit CsvRowWriter(std::ostream& out);
  /// Row i of `series`; with `field` the field columns, and with tracking_m holding one value a
  /// row (tracking_m.size() == series.t_s.size()) the tracking_error_m column.
  void Row(const sim::SimSeries& series, std::size_t i, bool field, const std::vector<double>& tracking_m);
  /// Hands the buffered text to the stream (it does not flush the stream itself).
  void Flush();

 private:
  void Fixed(double value, int decimals);

  std::ostream& out_;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
};

/// Rows above which the plot draws a decimated copy of the CSV (<name>-plot.csv): 2 500 buckets,
/// about three per pixel of the 900-pixel-wide time-history plot, so the envelope looks the same;
/// more rows only cost gnuplot time (the Test 1 plots were half of reproduce's gnuplot time).
inline constexpr std::size_t kMaxPlotRows = 5000;

/// Rows of a run without a field as they come (sim::SeriesSink): each one to the CSV, a
/// decimated copy to the plot CSV (when its path is not empty), into the streamed metrics (RMS
/// error from `metrics_from_s`, peak load, loads for the 95th percentile), and into kept() only
/// the columns the test's other metrics read (keep_signals: time, target, measured;
/// keep_pressures: also p_a, p_b). Memory stays flat for a constant target; a step or sine keeps
/// 24-40 bytes a row.
class RunStream final : public sim::SeriesSink {
 public:
  RunStream(const std::string& csv_path, const std::string& plot_csv_path, std::size_t bucket_rows,
            double metrics_from_s, bool keep_pressures, bool keep_signals);
  void OnRows(const sim::SimSeries& rows) override;
  /// Ends the files; throws std::runtime_error on a write error or a diverged run.
  void Finish();
  const StreamedMetrics& streamed() const { return streamed_; }
  const sim::SimSeries& kept() const { return kept_; }

 private:
  void AddToBucket(const sim::SimSeries& rows, std::size_t i);
  void FlushBucket();

  std::string csv_path_;
  std::string plot_path_;
  std::size_t bucket_rows_;
  double from_s_;
  bool keep_pressures_;
  bool keep_signals_;
  std::ofstream csv_;
  std::ofstream plot_;
  CsvRowWriter csv_rows_;
  CsvRowWriter plot_rows_;
  sim::SimSeries bucket_;
  sim::SimSeries kept_;
  std::vector<double> window_loads_n_;
  StreamedMetrics streamed_;
  std::string diverged_;
};

/// How the run was calibrated before it ran (RunScenario's first part).
struct RunCalibration {
  double tau_dt_s = 0.0;       ///< the steering ECU's tau_DT (given or identified)
  bool orifice_sized = false;  ///< the HIL orifice was sized from a peak load
};

/// One repetition's record in the JSON document.
nlohmann::json RepetitionDocument(int index, const sim::SimConfig& config, const std::string& csv_path,
                                  const sim::SimResult& result, bool has_path, const nlohmann::json& metrics);

/// The JSON document of a scenario's runs: "scenario", "file", "description", "metrics" (mean),
/// "metrics_spread", "config", "run" (of the first repetition, `first`; wall time of all),
/// "repetitions" (`repetition_docs`) and "notes"; "outputs" is added by the caller.
nlohmann::json RunDocument(const Scenario& scenario, const RunCalibration& calibration,
                           const sim::SimResult& first, const std::vector<nlohmann::json>& repetition_metrics,
                           const nlohmann::json& repetition_docs, const guidance::Path* path);

/// The files the plots read: `base` (<out_dir>/<stem>), the first repetition's CSV, its
/// decimated copy (empty: none) and the reference path's CSV (empty: no path).
struct RunFiles {
  std::string base;
  std::string csv_path;
  std::string plot_csv_path;
  std::string path_csv_path;
};
struct DrawnPlots {
  std::vector<std::string> plots;  ///< every image drawn, the time history first
  std::string time_history;        ///< <base>.svg when it was drawn, else empty
  std::string error;               ///< what gnuplot said where a plot failed ("; " between)
};
/// Draws <base>.svg (time history of the first repetition: angles, tracking error with a path,
/// valve or EPS, pressures and load, supply with the EHPV), and in field tests <base>-overhead.svg
/// (every repetition's track over the path) and <base>-rms.svg (RMS errors per repetition).
DrawnPlots DrawRunPlots(const Scenario& scenario, const RunFiles& files,
                        const std::vector<nlohmann::json>& repetition_metrics, bool has_path);

/// Writes `doc` to `path` (2-space indented); std::runtime_error when it cannot.
void WriteJsonFile(const std::string& path, const nlohmann::json& doc);

}  // namespace ehsteer::experiments
