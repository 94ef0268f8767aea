// Beyond the thesis (issue 12): the thesis's controllers against the new ones on the same twin,
// the same scenarios and the same seeds, row by row of the target table.
//
// Each row pairs a thesis scenario (scenarios/thesis/X.toml) with its copy under
// scenarios/beyond/ that changes only the controller (controller.kind = "smith", or
// eps.controller_kind = "delay_aware"), runs both with RunScenario (every repetition) and scores
// the row's metric against its target: "half" (new <= thesis / 2) or an absolute bound.
// The impulse count of the Test 2 line (first repetition, the steering ECU's controller
// counter) compares the thesis's direction rule with the hysteresis (controller.direction).
// `ehsteer compare --beyond` prints the table and draws out_dir/beyond-*.svg; `ehsteer
// reproduce` adds it as its "beyond the thesis" section.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "experiments/report.h"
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
  /// Static-friction impulses on the Test 2 line (first repetition).
  std::uint64_t impulses_thesis = 0, impulses_hysteresis = 0, impulses_smith = 0;
  std::vector<std::string> plots;
};

/// The issue-12 rows (steering and EPS), not yet run.
std::vector<BeyondRow> BeyondRows();

/// Static-friction impulses the steering ECU's controller fired in the first repetition.
std::uint64_t CountImpulses(Scenario scenario);

/// Runs every row (scenario files under `scenarios_root`, `sets` applied to each), prints the
/// table and draws the bar charts into out_dir. A row whose run fails is reported NOT MET.
BeyondResult CompareBeyond(const std::string& scenarios_root, const std::vector<std::string>& sets,
                           const std::string& out_dir, std::ostream& out);

/// The report section: the table as notes, the bar charts (file names relative to out_dir).
ReportEntry BeyondReportEntry(const BeyondResult& result);

}  // namespace ehsteer::experiments
