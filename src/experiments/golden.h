// Golden trajectories: reference runs of the twin kept as CSV in the repository
// (src/experiments/test/golden/, docs/golden.md), so that any change of the physics, the
// controllers or the network shows up as a failing test and, once intended, as a reviewed diff.
//
// A golden file is the time-series CSV that `ehsteer run` writes for the scenario's first
// repetition (every column, by name), kept at every `period_s`, after '#' comment lines that name
// the scenario and the command that regenerates it. Regeneration is on purpose only:
//   cmake --build build --target golden-regenerate      (= ehsteer golden --regenerate)
//
// Comparison (CompareGolden): the two tables must have the same columns (by name, any order) and
// rows at the same times; every value must lie within its column's tolerance (GoldenToleranceFor:
// one table, by column name or unit suffix, each with its reason). The result names the first
// signal and time that differ, then each differing signal's count and largest deviation.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace ehsteer::experiments {

/// One reference run: a scenario file (relative to the source tree) and the golden sample period.
struct GoldenCase {
  std::string name;           ///< file stem: <dir>/<name>.csv
  std::string scenario_file;  ///< relative to the source tree
  double period_s = 0.01;     ///< golden rows every period_s (a multiple of the scenario's log period)
};
/// The three reference runs of issue 8: step-ehpv, hil-sine-p-dt-db-sf, path-test2-ehpv.
const std::vector<GoldenCase>& GoldenCases();
/// The folder of the golden files, relative to the source tree.
inline constexpr const char* kGoldenDir = "src/experiments/test/golden";
/// The command that regenerates them (printed in every failure and in the files' header).
inline constexpr const char* kGoldenRegenerateCommand = "cmake --build build --target golden-regenerate";

/// A column's tolerance: |golden - now| <= abs; `reason` says why that much.
struct GoldenTolerance {
  std::string match;  ///< a column name, or a unit suffix beginning with '_' ("_bar")
  double abs = 0.0;
  std::string unit;
  std::string reason;
};
/// Every tolerance rule, exact column names first, then unit suffixes.
const std::vector<GoldenTolerance>& GoldenTolerances();
/// The rule for `column` (an exact name wins over a suffix); nullptr when none applies.
const GoldenTolerance* GoldenToleranceFor(const std::string& column);

struct GoldenTable {
  std::vector<std::string> comments;  ///< header lines without the leading "# "
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< rows[i][j]: value of columns[j]
  int Column(const std::string& name) const;  ///< index, or -1
};

/// Reads a CSV (with optional '#' comment lines before the header). Throws ConfigError naming
/// the file and line for a missing file, a ragged row or a value that is not a number.
GoldenTable ReadGoldenCsv(const std::string& path);
/// Writes `table` (comments, header, rows with the given text) to `path`.
void WriteGoldenCsv(const std::string& path, const GoldenTable& table,
                    const std::vector<std::vector<std::string>>& cells);

/// Runs `golden_case` from `source_dir` (first repetition, no plots; scratch files go to
/// `work_dir`) and returns its golden table (and in `cells` the CSV text of every value).
GoldenTable ProduceGolden(const std::string& source_dir, const GoldenCase& golden_case,
                          const std::string& work_dir, std::vector<std::vector<std::string>>* cells = nullptr);

struct GoldenDiff {
  bool same = true;
  std::string report;  ///< empty when same; otherwise the first difference and a per-signal summary
};
/// Compares a run against its golden table (see the header comment).
GoldenDiff CompareGolden(const GoldenTable& golden, const GoldenTable& now, const std::string& name);

/// `ehsteer golden`: runs every case from `source_dir`; with `regenerate` rewrites the files,
/// otherwise compares and prints each difference. Returns the number of cases that differ (0 with
/// regenerate). Throws ConfigError when `source_dir` is not the source tree.
int RunGolden(const std::string& source_dir, bool regenerate, std::ostream& out);

}  // namespace ehsteer::experiments
