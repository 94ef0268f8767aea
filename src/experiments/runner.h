// Runs one scenario end to end: (identify tau_DT when the scenario does not set it) -> closed
// loop on the twin -> time-series CSV, plot (gnuplot SVG), metrics JSON.
//
// Metric names (inside "metrics", null where a metric does not apply to the test):
//   rms_angle_error_deg, first_motion_s, pressure_onset_s, settle_s, steady_state_error_pct,
//   lag_s, max_stall_after_reversal_s, mean_stall_after_reversal_s, peak_load_n, p95_load_n,
//   bus_load_ch1_pct, bus_load_ch2_pct, rms_tracking_error_straight_m,
//   rms_tracking_error_curve_m. Definitions: docs/metrics.md.
// A scenario with repetitions = n runs n times with moved seeds: "metrics" is the mean over the
// runs, "metrics_spread" their sample standard deviation, "repetitions" each run's metrics.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/scenario.h"
#include "guidance/path.h"

namespace ehsteer::experiments {

struct RunOptions {
  std::string out_dir = "out";
  bool plots = true;
  sim::ProgressFn progress;
};

struct RunOutput {
  nlohmann::json doc;  ///< {"scenario", "file", "metrics", "config", "notes"}
  std::string csv_path;
  std::string plot_path;  ///< the time-history plot; empty when plots are off or gnuplot failed
  std::vector<std::string> plots;  ///< every plot drawn (field tests add overhead view, RMS bars)
  std::string json_path;
  std::string plot_error;
  sim::SimResult result;  ///< of the first repetition (wall_time_s: all repetitions)
};

/// The file-name stem of a run's outputs: `name` with every byte outside [A-Za-z0-9._+-]
/// (slashes, NUL, spaces, control and non-ASCII bytes) replaced by '_', a leading '.' by '_'
/// ("..", ".hidden"), at most 100 bytes, "unnamed" when empty. It never holds a '/' or
/// names "." or "..", so <out_dir>/<stem>.* stays inside out_dir whatever the scenario's name.
std::string OutputStem(const std::string& name);
/// A metric as a number scaled by k, NaN when it is null (plots draw no bar for NaN).
double MetricOrNan(const nlohmann::json& value, double k = 1.0);
/// The metrics of a run that were computed while its rows streamed by (RunScenario's long-run
/// path): exact, the same sums the batch functions form, in the same order.
struct StreamedMetrics {
  bool have_target = true;     ///< every target sample finite
  double rms_sum_sq = 0.0;     ///< sum of (target - measured)^2 from the metrics window on
  std::size_t rms_samples = 0;
  double peak_load_n = 0.0;    ///< max |load_n|
  std::optional<double> p95_load_n;  ///< 95th percentile of |load_n| from the metrics window on
};
/// Metrics from `series` (it needs only the columns the test's metrics read when `streamed`
/// supplies the RMS error and the peak load). A non-finite load or measured angle (the model
/// diverged) throws std::runtime_error naming the column and the time.
nlohmann::json ComputeMetricsOf(const Scenario& scenario, const sim::SimResult& result,
                                const sim::SimSeries& series, const StreamedMetrics* streamed,
                                const guidance::Path* path);
/// Metrics of a finished run of `scenario`. `path`: the scenario's reference path when the caller
/// has built it already (nullptr: built here when the scenario has one).
nlohmann::json ComputeMetrics(const Scenario& scenario, const sim::SimResult& result,
                              const guidance::Path* path = nullptr);
/// Runs and writes <out_dir>/<OutputStem(name)>.csv, .svg, .json; runs without a field stream
/// their rows (the CSV is written as the run goes, memory stays flat for a constant target) and
/// a run of more than 20 000 rows is plotted from a decimated copy, <name>-plot.csv; the JSON holds "scenario", "file",
/// "description", "metrics", "config", "run", "notes" and "outputs". Throws ConfigError on bad input,
/// std::runtime_error when an output cannot be written.
RunOutput RunScenario(Scenario scenario, const RunOptions& options);
/// The scenario's tau_DT: as given, or identified on the same twin (SYSTEM.md 6).
double ResolveDeadTime(Scenario& scenario);
/// A HIL load given as a peak: the orifice area that makes the run's measured peak load the
/// wanted one, found as the thesis did on the rig - run, read the force peak, re-set the
/// orifice (F ~ 1/Apv^2, so Apv *= sqrt(F_measured / F_wanted)) - starting from the area that
/// gives the peak at the target's nominal peak speed. Sets load.orifice_area_mm2; returns it.
/// Runs the closed loop up to 8 times; stops within 3 % of the wanted peak.
double ResolveLoadOrifice(Scenario& scenario);

}  // namespace ehsteer::experiments
