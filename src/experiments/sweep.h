// Parameter sweeps (issue 12 section 3): the cartesian grid of --set overrides of one scenario,
// run on N threads, one CSV row per run.
//
// Grid: axes k = 0..K-1, axis k a key with n_k values ("key=v1,v2,..."; each value is TOML as in
// --set: 3.5, true, "sine"). Run index i in [0, prod n_k) is the mixed-radix number whose digit
// for the LAST axis varies fastest:
//   i = sum_k d_k * prod_{j>k} n_j,   run i sets axis k to its value d_k.
// Shard i/n runs only the indices with index % n == i (0 <= i < n), so n independent processes
// (Slurm array tasks, GNU parallel jobs) together run every index exactly once; their CSVs have
// the same header and concatenate (docs/sweep.md).
// Calibration: tau_DT is resolved ONCE on the base scenario (its own value, or `identify
// deadtime` on the base twin) and held for every run, as a tractor calibrated once and then
// driven at other oil temperatures and flows; `calibrate_each` re-identifies per run instead.
// CSV (<out>/sweep.csv, or sweep-shard-<i>-of-<n>.csv): index, one column per axis (the value as
// given), tau_dt_s, every metric of the run's JSON "metrics" (the union over the rows, in the
// first row's order; empty for null), wall_s, error (empty when the run succeeded; a run that
// throws is a row with its message, the others go on).
// Plot (<stem>.svg, gnuplot): one metric against the first axis, one line per combination of the
// other axes (the first axis must be numeric for the plot; else no plot, said in plot_error).
// Errors: a grid that is empty, malformed, repeats a key, or whose value the key refuses throws
// ConfigError naming the key and the value, before any run.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/scenario.h"

namespace ehsteer::experiments {

struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

struct SweepShard {
  std::size_t index = 0;
  std::size_t count = 1;
};

/// "key=v1,v2,..." -> axis. Throws ConfigError("--grid ...") naming the spec.
SweepAxis ParseGridAxis(const std::string& spec);
/// "i/n" with 0 <= i < n. Throws ConfigError("--shard", ...).
SweepShard ParseShard(const std::string& spec);
/// prod n_k (0 for no axes). Throws ConfigError when it exceeds kMaxSweepRuns.
std::size_t GridSize(const std::vector<SweepAxis>& axes);
inline constexpr std::size_t kMaxSweepRuns = 1'000'000;
/// The "key=value" assignments of run `index` (see the header comment).
std::vector<std::string> GridPoint(const std::vector<SweepAxis>& axes, std::size_t index);
/// The indices of a shard, ascending.
std::vector<std::size_t> ShardIndices(std::size_t grid_size, const SweepShard& shard);
/// Checks every axis on a copy of `base`: known key, no key twice, every value accepted
/// (ApplySetting). Throws ConfigError naming the key and the value.
void ValidateGrid(const Scenario& base, const std::vector<SweepAxis>& axes);

struct SweepOptions {
  std::vector<SweepAxis> axes;
  SweepShard shard;
  unsigned jobs = 0;           ///< threads; 0: every core (std::thread::hardware_concurrency)
  std::string out_dir = "out/sweep";
  std::string plot_metric;     ///< "" : rms_angle_error_deg, else the first numeric metric
  bool plots = true;
  bool calibrate_each = false;
  /// Called (from the worker threads, serialised) after each run: done, total, the row.
  std::function<void(std::size_t, std::size_t, const nlohmann::json&)> progress;
};

struct SweepResult {
  std::vector<nlohmann::json> rows;  ///< by index: {"index", "settings", "tau_dt_s", "metrics", "wall_s", "error"}
  std::string csv_path;
  std::string plot_path;   ///< empty without a plot
  std::string plot_error;
  double tau_dt_s = 0.0;   ///< the one calibration (NaN with calibrate_each)
};

/// Runs the shard's part of the grid. Throws ConfigError for a bad grid, std::runtime_error
/// when the CSV cannot be written.
SweepResult RunSweep(const Scenario& base, const SweepOptions& options);

/// The CSV text of `rows` (header + one line per row), as RunSweep writes it.
std::string SweepCsv(const std::vector<SweepAxis>& axes, const std::vector<nlohmann::json>& rows);

}  // namespace ehsteer::experiments
