// Beyond the thesis (issue 12): the thesis's controllers against the new ones on the same twin,
// the same scenarios and the same seeds, row by row of the target table.
//
// Each row pairs a thesis scenario (scenarios/thesis/X.toml) with its copy under
// scenarios/beyond/ that changes only the controller (controller.kind = "smith", or
// eps.controller_kind = "delay_aware", or the tracker: tracker.law = "delay_compensated"), runs both with RunScenario (every repetition; reproduce reuses its own runs of the thesis files) and scores
// the row's metric against its target: "half" (new <= thesis / 2) or an absolute bound.
// The impulse count of the Test 2 line (first repetition, the steering ECU's controller
// counter) compares the thesis's direction rule with the hysteresis (controller.direction).
// `ehsteer compare --beyond` prints the table and draws out_dir/beyond-*.svg; `ehsteer
// reproduce` adds it as its "beyond the thesis" section, reusing its own runs of the thesis
// files (same files, same seeds: the same results) and running only the others.
// In three parts: PlanBeyond loads every file once (all valid before any runs), the runs and
// the impulse counts go to RunTasks (experiments/runner.h), ReportBeyond scores and prints.
#pragma once

#include <cstdint>
#include <ostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/report.h"
#include "experiments/runner.h"
#include "experiments/scenario.h"

namespace ehsteer::experiments {

struct BeyondRow {
  std::string what;            ///< the issue's row
  std::string thesis_file;     ///< relative to the scenarios root
  std::string beyond_file;
  std::string metric;          ///< a key of the run's "metrics"
  double scale = 1.0;          ///< printed value = metric * scale
  std::string unit;
  double absolute_target = 0.0;  ///< > 0: new <= this (in printed units); 0: new <= thesis / 2
  // Results
  double thesis = 0.0, thesis_sd = 0.0, beyond = 0.0, beyond_sd = 0.0, target = 0.0;
  bool met = false;
  std::string error{};         ///< non-empty: a run failed (the row is NOT MET)
};

struct BeyondResult {
  std::vector<BeyondRow> rows;
  /// Static-friction impulses on the Test 2 line (first repetition): the thesis rule, the
  /// hysteresis on the thesis controller, the Smith predictor; nullopt where that run failed.
  std::optional<std::uint64_t> impulses_thesis, impulses_hysteresis, impulses_smith;
  std::vector<std::string> plots;
};

/// The issue-12 rows (steering, EPS and path tracking), not yet run.
std::vector<BeyondRow> BeyondRows();

/// Static-friction impulses the steering ECU's controller fired in the first repetition (the
/// count RunScenario records as the repetition's `controller_impulses`).
std::uint64_t CountImpulses(Scenario scenario);

/// The rows' scenarios: each file the rows name (and the impulse count's two), once, in row
/// order, loaded from `scenarios_root` with `sets` applied.
struct BeyondPlan {
  std::vector<BeyondRow> rows;
  std::vector<std::string> files;   ///< relative to the scenarios root
  std::vector<Scenario> scenarios;  ///< of `files`, index by index
};
/// Throws ConfigError for a bad scenario (nothing has run then).
BeyondPlan PlanBeyond(const std::string& scenarios_root, const std::vector<std::string>& sets);

/// A finished run of one of the plan's files: its metrics (mean and spread over the
/// repetitions) and its first repetition's static-friction impulses, or the error that stopped it.
struct BeyondRun {
  nlohmann::json metrics;
  nlohmann::json metrics_spread;
  std::string error;
  std::uint64_t first_impulses = 0;
};
/// A run of `RunScenario` as the plan's run: metrics, spread, the first repetition's impulses.
BeyondRun ToBeyondRun(const nlohmann::json& run_document);
/// The one impulse count no row's run makes: the Test 2 line with the hysteresis rule on the
/// thesis controller (the thesis rule's and the Smith predictor's come from their rows' runs).
struct BeyondImpulses {
  std::uint64_t hysteresis = 0;
  std::string error;
};
/// That count as a task writing into `impulses` (which must outlive it).
Task HysteresisImpulseTask(const BeyondPlan& plan, BeyondImpulses& impulses);

/// Scores every row from `runs` (runs[k]: the run of plan.files[k]), prints the table and draws
/// the bar charts into out_dir. A row whose run failed is reported NOT MET.
BeyondResult ReportBeyond(const BeyondPlan& plan, const std::vector<BeyondRun>& runs,
                          const BeyondImpulses& impulses, const std::string& out_dir, std::ostream& out);

/// All three parts: every file run (RunScenario, no plots, outputs into out_dir) on every core.
BeyondResult CompareBeyond(const std::string& scenarios_root, const std::vector<std::string>& sets,
                           const std::string& out_dir, std::ostream& out);

/// The report section: the table as notes, the bar charts (file names relative to out_dir).
ReportEntry BeyondReportEntry(const BeyondResult& result);

}  // namespace ehsteer::experiments
