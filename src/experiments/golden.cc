#include "experiments/golden.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "common/error.h"
#include "experiments/runner.h"
#include "experiments/scenario.h"

namespace ehsteer::experiments {

namespace {
namespace fs = std::filesystem;

// The rows of a golden file are log instants printed to the millisecond.
constexpr double kMsPerS = 1000.0;

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool SameValue(double a, double b, double tolerance) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::fabs(a - b) <= tolerance;
}

std::string Text(double v) { return std::isnan(v) ? std::string("NaN") : fmt::format("{:.6g}", v); }

// Rows of `table` (and `cells`) whose time is a whole multiple of period_s.
void Decimate(GoldenTable& table, std::vector<std::vector<std::string>>& cells, double period_s,
              const std::string& origin) {
  const int t = table.Column("time_s");
  if (t < 0) throw ConfigError(fmt::format("{}: no time_s column", origin));
  const long long period_ms = std::llround(period_s * kMsPerS);
  if (period_ms <= 0) ThrowConfigError("golden period_s", fmt::format("{}", period_s), "must be at least 1 ms");
  GoldenTable out;
  out.comments = table.comments;
  out.columns = table.columns;
  std::vector<std::vector<std::string>> kept;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    if (std::llround(table.rows[i][t] * kMsPerS) % period_ms != 0) continue;
    out.rows.push_back(table.rows[i]);
    kept.push_back(cells[i]);
  }
  table = std::move(out);
  cells = std::move(kept);
}

GoldenTable ReadCsv(const std::string& path, std::vector<std::vector<std::string>>* cells) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot open (golden files are regenerated with `{}`)", path,
                                         kGoldenRegenerateCommand));
  GoldenTable table;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line.front() == '#') {
      table.comments.push_back(line.size() > 2 && line[1] == ' ' ? line.substr(2) : line.substr(1));
      continue;
    }
    const auto fields = SplitCsvLine(line);
    if (table.columns.empty()) {
      table.columns = fields;
      continue;
    }
    if (fields.size() != table.columns.size()) {
      throw ConfigError(fmt::format("{}:{}: {} values for {} columns", path, line_no, fields.size(),
                                    table.columns.size()));
    }
    std::vector<double> row;
    for (std::size_t j = 0; j < fields.size(); ++j) {
      char* end = nullptr;
      const double v = std::strtod(fields[j].c_str(), &end);
      if (fields[j].empty() || end == nullptr || *end != '\0') {
        throw ConfigError(fmt::format("{}:{}: {} = \"{}\": not a number", path, line_no, table.columns[j], fields[j]));
      }
      row.push_back(v);
    }
    table.rows.push_back(std::move(row));
    if (cells) cells->push_back(fields);
  }
  if (table.columns.empty()) throw ConfigError(fmt::format("{}: no header line", path));
  return table;
}

struct SignalDiff {
  std::string column;
  std::size_t count = 0;
  double largest = 0.0;
  double largest_t = 0.0;
  double first_t = 0.0;
};

}  // namespace

const std::vector<GoldenCase>& GoldenCases() {
  // Step and HIL sine at the log period; the 65 s field run every 50 ms (its GNSS fixes come every
  // 200 ms, its tracker every 100 ms) so that each file stays under about 300 kB.
  static const std::vector<GoldenCase> cases = {
      {"step-ehpv", "scenarios/thesis/step-ehpv.toml", 0.01},
      {"hil-sine-p-dt-db-sf", "scenarios/thesis/hil-sine-p-dt-db-sf.toml", 0.01},
      {"path-test2-ehpv", "scenarios/thesis/path-test2-ehpv.toml", 0.05},
  };
  return cases;
}

const std::vector<GoldenTolerance>& GoldenTolerances() {
  // An unchanged twin reproduces a golden file digit for digit (the run is deterministic and the
  // file holds the very text `ehsteer run` prints), so these bounds are not noise margins: each is
  // the smallest change of its signal worth a reviewer's look, and never finer than the digits
  // the CSV prints.
  static const std::vector<GoldenTolerance> rules = {
      {"time_s", 1e-6, "s", "rows are log instants: the two runs must sample the same times"},
      {"setpoint", 0.5, "set-point (of 250)",
       "half a count of the Auxiliary Valve Command's flow byte (0.4 %/bit): less never reaches the valve"},
      {"spool", 1e-3, "fraction of stroke",
       "0.1 % of the 7 mm stroke (7 um), under the PVED-CC's 0.29 % ripple (docs/datasheets.md 3, PVEDCC-TI p. 7)"},
      {"column_deg", 0.05, "deg (steering column)",
       "a twentieth of a column degree: the orbitrol's overlap is +-5 deg (docs/system.md 4.3)"},
      {"_deg", 0.01, "deg",
       "a hundredth of a degree: 1/500 of the 5 deg sine, 1/1000 of the 10 deg step (docs/system.md 10); "
       "a model change that matters moves the steered angle by more"},
      {"_bar", 0.05, "bar", "0.05 bar: 1/7000 of the 0-35 MPa pressure sensors' span (docs/system.md 2), 1/200 of the PVP's 9-10 bar neutral pressure"},
      {"_n", 1.0, "N", "1 N, a thousandth of the 1 tf force sensor's span (docs/system.md 2)"},
      {"_lpm", 0.01, "L/min", "0.01 L/min, 1/1000 of the 9.5-19.3 L/min pump flows of the thesis"},
      {"_nm", 1e-3, "N m", "1 mN m, 1/500 of the EPS motor's 0.52 N m continuous torque (docs/system.md 2)"},
      {"_m", 1e-3, "m", "1 mm, a tenth of the RTK receiver's 1 cm (docs/system.md 2); tracking is scored in cm"},
  };
  return rules;
}

const GoldenTolerance* GoldenToleranceFor(const std::string& column) {
  const auto& rules = GoldenTolerances();
  for (const auto& r : rules) {
    if (r.match == column) return &r;
  }
  for (const auto& r : rules) {
    if (r.match.front() == '_' && column.size() > r.match.size() && column.ends_with(r.match)) return &r;
  }
  return nullptr;
}

int GoldenTable::Column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

GoldenTable ReadGoldenCsv(const std::string& path) { return ReadCsv(path, nullptr); }

void WriteGoldenCsv(const std::string& path, const GoldenTable& table,
                    const std::vector<std::vector<std::string>>& cells) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path));
  for (const auto& c : table.comments) out << "# " << c << "\n";
  for (std::size_t j = 0; j < table.columns.size(); ++j) out << (j ? "," : "") << table.columns[j];
  out << "\n";
  for (const auto& row : cells) {
    for (std::size_t j = 0; j < row.size(); ++j) out << (j ? "," : "") << row[j];
    out << "\n";
  }
  out.close();
  if (!out) throw std::runtime_error(fmt::format("error writing {}", path));
}

GoldenTable ProduceGolden(const std::string& source_dir, const GoldenCase& gc, const std::string& work_dir,
                          std::vector<std::vector<std::string>>* cells_out) {
  Scenario s = LoadScenario((fs::path(source_dir) / gc.scenario_file).string());
  s.repetitions = 1;  // the first repetition: its seeds are the scenario's own
  const double log_ms = s.sim.log_period_s * kMsPerS;
  const double ratio = gc.period_s * kMsPerS / log_ms;
  if (std::fabs(ratio - std::round(ratio)) > 1e-9 || std::round(ratio) < 1.0) {
    ThrowConfigError(gc.name + " golden period_s", fmt::format("{}", gc.period_s),
                     fmt::format("must be a whole multiple of the scenario's sim.log_period_s = {}", s.sim.log_period_s));
  }
  RunOptions ro;
  ro.out_dir = work_dir;
  ro.plots = false;
  const RunOutput out = RunScenario(s, ro);
  std::vector<std::vector<std::string>> cells;
  GoldenTable table = ReadCsv(out.csv_path, &cells);
  Decimate(table, cells, gc.period_s, out.csv_path);
  const auto& config = out.doc["config"];
  table.comments = {
      fmt::format("golden trajectory of {}: its first repetition as `ehsteer run` writes it, every {} s",
                  gc.scenario_file, gc.period_s),
      fmt::format("tau_dt_s = {} ({})",
                  config["tau_dt_s"].is_number() ? fmt::format("{:.4f}", config["tau_dt_s"].get<double>()) : "-",
                  config.value("tau_dt_source", std::string("-"))),
      fmt::format("regenerate on purpose only, and review the diff: {} (docs/golden.md)", kGoldenRegenerateCommand),
      "tolerances per signal: src/experiments/golden.cc, GoldenTolerances",
  };
  if (cells_out) *cells_out = std::move(cells);
  return table;
}

GoldenDiff CompareGolden(const GoldenTable& golden, const GoldenTable& now, const std::string& name) {
  std::vector<std::string> problems;
  std::vector<std::pair<int, int>> pairs;  // (golden column, now column)
  for (std::size_t j = 0; j < golden.columns.size(); ++j) {
    const std::string& c = golden.columns[j];
    const int k = now.Column(c);
    if (k < 0) {
      problems.push_back(fmt::format("signal {} is in the golden file but not in the run", c));
    } else if (!GoldenToleranceFor(c)) {
      problems.push_back(fmt::format("signal {} has no tolerance: state one in GoldenTolerances "
                                     "(src/experiments/golden.cc)", c));
    } else {
      pairs.emplace_back(static_cast<int>(j), k);
    }
  }
  for (const auto& c : now.columns) {
    if (golden.Column(c) < 0) {
      problems.push_back(fmt::format("signal {} is in the run but not in the golden file", c));
      if (!GoldenToleranceFor(c)) {
        problems.push_back(fmt::format("signal {} has no tolerance: state one in GoldenTolerances "
                                       "(src/experiments/golden.cc)", c));
      }
    }
  }
  const int tg = golden.Column("time_s");
  const int tn = now.Column("time_s");
  auto last_t = [](const GoldenTable& t, int col) { return t.rows.empty() || col < 0 ? 0.0 : t.rows.back()[col]; };
  if (golden.rows.size() != now.rows.size()) {
    problems.push_back(fmt::format("rows: the golden file has {} to t = {:.3f} s, the run {} to t = {:.3f} s",
                                   golden.rows.size(), last_t(golden, tg), now.rows.size(), last_t(now, tn)));
  }
  std::vector<SignalDiff> diffs;
  std::string first;
  if (tg >= 0 && tn >= 0) {
    const std::size_t n = std::min(golden.rows.size(), now.rows.size());
    for (std::size_t i = 0; i < n; ++i) {
      const double t = golden.rows[i][tg];
      if (!SameValue(t, now.rows[i][tn], GoldenToleranceFor("time_s")->abs)) {
        problems.push_back(fmt::format("row {}: the golden file is at t = {:.3f} s, the run at t = {:.3f} s "
                                       "(compared up to there)", i + 1, t, now.rows[i][tn]));
        break;
      }
      for (const auto& [j, k] : pairs) {
        const double a = golden.rows[i][j];
        const double b = now.rows[i][k];
        const GoldenTolerance& tol = *GoldenToleranceFor(golden.columns[j]);
        if (SameValue(a, b, tol.abs)) continue;
        const std::string& c = golden.columns[j];
        auto it = std::find_if(diffs.begin(), diffs.end(), [&](const SignalDiff& d) { return d.column == c; });
        if (it == diffs.end()) it = diffs.insert(diffs.end(), SignalDiff{c, 0, 0.0, t, t});
        const double d = std::isnan(a - b) ? INFINITY : std::fabs(a - b);
        ++it->count;
        if (d > it->largest) {
          it->largest = d;
          it->largest_t = t;
        }
        if (first.empty()) {
          first = fmt::format("first difference: {} at t = {:.3f} s: golden {}, now {} (|diff| {} > {} {}: {})", c, t,
                              Text(a), Text(b), Text(d), tol.abs, tol.unit, tol.reason);
        }
      }
    }
  } else {
    problems.push_back("no time_s column to line the rows up");
  }
  GoldenDiff result;
  result.same = problems.empty() && diffs.empty();
  if (result.same) return result;
  std::string& r = result.report;
  r = fmt::format("golden trajectory {} differs from {}/{}.csv\n", name, kGoldenDir, name);
  if (!first.empty()) r += "  " + first + "\n";
  for (const auto& d : diffs) {
    const GoldenTolerance& tol = *GoldenToleranceFor(d.column);
    r += fmt::format("  {}: {} of {} samples outside +-{} {}, largest {} at t = {:.3f} s (first at t = {:.3f} s)\n",
                     d.column, d.count, std::min(golden.rows.size(), now.rows.size()), tol.abs, tol.unit,
                     Text(d.largest), d.largest_t, d.first_t);
  }
  for (const auto& p : problems) r += "  " + p + "\n";
  r += fmt::format("If the change of the model is intended, regenerate the golden files and review their diff:\n"
                   "  {} && git diff --stat {}\n", kGoldenRegenerateCommand, kGoldenDir);
  return result;
}

int RunGolden(const std::string& source_dir, bool regenerate, std::ostream& out) {
  const fs::path dir = fs::path(source_dir) / kGoldenDir;
  if (!fs::is_directory(fs::path(source_dir) / "scenarios" / "thesis") || !fs::is_directory(dir.parent_path())) {
    throw ConfigError(fmt::format("--source-dir {}: not the ehsteer source tree (no scenarios/thesis or {})",
                                  source_dir, dir.parent_path().string()));
  }
  const fs::path work = fs::temp_directory_path() / fmt::format("ehsteer-golden-{}", ::getpid());
  fs::create_directories(dir);
  int differing = 0;
  for (const auto& gc : GoldenCases()) {
    std::vector<std::vector<std::string>> cells;
    const GoldenTable now = ProduceGolden(source_dir, gc, work.string(), &cells);
    const fs::path file = dir / (gc.name + ".csv");
    const bool had = fs::exists(file);
    GoldenDiff diff;
    if (had) diff = CompareGolden(ReadGoldenCsv(file.string()), now, gc.name);
    if (regenerate) {
      WriteGoldenCsv(file.string(), now, cells);
      out << fmt::format("wrote {} ({} rows, {} signals, {} kB): {}\n", file.string(), now.rows.size(),
                         now.columns.size(), (fs::file_size(file) + 512) / 1024,
                         !had ? "new" : diff.same ? "unchanged within the tolerances" : "CHANGED");
      if (!diff.same) out << diff.report;
    } else if (!had) {
      ++differing;
      out << fmt::format("golden trajectory {}: no file {} (create it with `{}`)\n", gc.name, file.string(),
                         kGoldenRegenerateCommand);
    } else if (diff.same) {
      out << fmt::format("golden trajectory {}: same ({} rows, {} signals)\n", gc.name, now.rows.size(),
                         now.columns.size());
    } else {
      ++differing;
      out << diff.report;
    }
  }
  std::error_code ignored;
  fs::remove_all(work, ignored);
  return differing;
}

}  // namespace ehsteer::experiments
