#include "experiments/sweep.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "common/error.h"
#include "experiments/plot.h"
#include "experiments/runner.h"

namespace ehsteer::experiments {
namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

/// Splits on commas outside double quotes (a TOML string value may hold a comma).
std::vector<std::string> SplitValues(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char ch : s) {
    if (ch == '"') quoted = !quoted;
    if (ch == ',' && !quoted) {
      out.push_back(Trim(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(Trim(cur));
  return out;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += "\"\"";
    else if (ch == '\n' || ch == '\r') q += ' ';
    else q += ch;
  }
  return q + "\"";
}

std::string NumberText(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_number()) return fmt::format("{:.9g}", v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

/// The metric columns: the union over the rows, in order of first appearance.
std::vector<std::string> MetricColumns(const std::vector<nlohmann::json>& rows) {
  std::vector<std::string> cols;
  std::set<std::string> seen;
  for (const auto& r : rows) {
    if (!r.contains("metrics") || !r["metrics"].is_object()) continue;
    for (const auto& [k, v] : r["metrics"].items()) {
      if (seen.insert(k).second) cols.push_back(k);
    }
  }
  return cols;
}

bool ParseDouble(const std::string& s, double* out) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) return false;
    *out = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

SweepAxis ParseGridAxis(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos) {
    ThrowConfigError("--grid", spec, "expected key=v1,v2,... (no '=')");
  }
  SweepAxis a;
  a.key = Trim(spec.substr(0, eq));
  if (a.key.empty()) ThrowConfigError("--grid", spec, "no key before '='");
  a.values = SplitValues(spec.substr(eq + 1));
  std::set<std::string> seen;
  for (const auto& v : a.values) {
    if (v.empty()) ThrowConfigError("--grid " + a.key, "\"" + spec.substr(eq + 1) + "\"", "an empty value");
    if (!seen.insert(v).second) ThrowConfigError("--grid " + a.key, v, "the value is given twice");
  }
  return a;
}

SweepShard ParseShard(const std::string& spec) {
  const auto slash = spec.find('/');
  const auto bad = [&](const char* why) { ThrowConfigError("--shard", spec, why); };
  if (slash == std::string::npos) bad("expected i/n, e.g. 0/4");
  double i = 0.0, n = 0.0;
  const std::string si = Trim(spec.substr(0, slash)), sn = Trim(spec.substr(slash + 1));
  if (!ParseDouble(si, &i) || !ParseDouble(sn, &n) || i != std::floor(i) || n != std::floor(n)) {
    bad("i and n must be whole numbers");
  }
  if (n < 1 || n > 1e6) bad("n must be in [1, 1000000]");
  if (i < 0 || i >= n) bad("i must be in [0, n - 1] (Slurm: $SLURM_ARRAY_TASK_ID with --array=0-(n-1))");
  return {static_cast<std::size_t>(i), static_cast<std::size_t>(n)};
}

std::size_t GridSize(const std::vector<SweepAxis>& axes) {
  if (axes.empty()) return 0;
  std::size_t n = 1;
  for (const auto& a : axes) {
    if (a.values.empty()) ThrowConfigError("--grid " + a.key, "(none)", "give at least one value");
    if (n > kMaxSweepRuns / a.values.size()) {
      ThrowConfigError("--grid", a.key, fmt::format("the grid exceeds {} runs", kMaxSweepRuns));
    }
    n *= a.values.size();
  }
  return n;
}

std::vector<std::string> GridPoint(const std::vector<SweepAxis>& axes, std::size_t index) {
  std::vector<std::string> out(axes.size());
  for (std::size_t k = axes.size(); k-- > 0;) {
    const std::size_t n = axes[k].values.size();
    out[k] = axes[k].key + "=" + axes[k].values[index % n];
    index /= n;
  }
  return out;
}

std::vector<std::size_t> ShardIndices(std::size_t grid_size, const SweepShard& shard) {
  std::vector<std::size_t> out;
  for (std::size_t i = shard.index; i < grid_size; i += shard.count) out.push_back(i);
  return out;
}

void ValidateGrid(const Scenario& base, const std::vector<SweepAxis>& axes) {
  if (axes.empty()) ThrowConfigError("--grid", "(none)", "give at least one --grid key=v1,v2,...");
  GridSize(axes);
  std::set<std::string> keys;
  for (const auto& a : axes) {
    if (!keys.insert(a.key).second) ThrowConfigError("--grid", a.key, "the key is given in two --grid options");
    for (const auto& v : a.values) {
      Scenario s = base;
      try {
        ApplySetting(s, a.key + "=" + v);
      } catch (const ConfigError& e) {
        ThrowConfigError("--grid " + a.key, v, e.what());
      }
    }
  }
}

std::string SweepCsv(const std::vector<SweepAxis>& axes, const std::vector<nlohmann::json>& rows) {
  const auto metrics = MetricColumns(rows);
  std::ostringstream o;
  o << "index";
  for (const auto& a : axes) o << ',' << CsvField(a.key);
  o << ",tau_dt_s";
  for (const auto& m : metrics) o << ',' << CsvField(m);
  o << ",wall_s,error\n";
  for (const auto& r : rows) {
    o << r["index"].get<std::size_t>();
    for (const auto& a : axes) o << ',' << CsvField(r["settings"].value(a.key, ""));
    o << ',' << NumberText(r.value("tau_dt_s", nlohmann::json()));
    for (const auto& m : metrics) {
      const auto it = r["metrics"].find(m);
      o << ',' << CsvField(it == r["metrics"].end() ? "" : NumberText(*it));
    }
    o << ',' << NumberText(r["wall_s"]) << ',' << CsvField(r.value("error", "")) << '\n';
  }
  return o.str();
}

namespace {

/// metric against the first axis, one column per combination of the other axes.
void Plot(const std::vector<SweepAxis>& axes, const std::vector<nlohmann::json>& rows, const std::string& metric,
          const std::string& stem, SweepResult& result) {
  std::vector<double> xs;
  for (const auto& v : axes[0].values) {
    double x = 0.0;
    if (!ParseDouble(v, &x)) {
      result.plot_error = fmt::format("no plot: the first axis ({}) is not numeric ({})", axes[0].key, v);
      return;
    }
    xs.push_back(x);
  }
  // series label -> x value index -> metric
  std::map<std::string, std::vector<double>> series;
  std::vector<std::string> order;
  for (const auto& r : rows) {
    std::string label;
    for (std::size_t k = 1; k < axes.size(); ++k) {
      label += (label.empty() ? "" : ", ") + axes[k].key + " = " + r["settings"].value(axes[k].key, "");
    }
    if (label.empty()) label = metric;
    auto [it, fresh] = series.try_emplace(label, std::vector<double>(xs.size(), std::nan("")));
    if (fresh) order.push_back(label);
    const std::string xv = r["settings"].value(axes[0].key, "");
    for (std::size_t j = 0; j < xs.size(); ++j) {
      if (axes[0].values[j] == xv) {
        const auto m = r["metrics"].find(metric);
        it->second[j] = m == r["metrics"].end() ? std::nan("") : MetricOrNan(*m);
      }
    }
  }
  const std::string csv = stem + "-plot.csv";
  {
    std::ofstream f(csv);
    f << "x";
    for (std::size_t c = 0; c < order.size(); ++c) f << ",s" << c;
    f << "\n";
    for (std::size_t j = 0; j < xs.size(); ++j) {
      f << fmt::format("{:.9g}", xs[j]);
      for (const auto& l : order) {
        const double v = series[l][j];
        f << ',' << (std::isfinite(v) ? fmt::format("{:.9g}", v) : std::string("NaN"));
      }
      f << "\n";
    }
    if (!f) throw std::runtime_error("cannot write " + csv);
  }
  PlotSpec spec;
  spec.csv_path = csv;
  spec.time_column = "x";
  spec.xlabel = axes[0].key;
  spec.output_path = stem + ".svg";
  spec.title = "sweep: " + metric + " against " + axes[0].key;
  PlotPanel panel;
  panel.ylabel = metric;
  for (std::size_t c = 0; c < order.size(); ++c) {
    panel.lines.push_back(Line{order[c], fmt::format("s{}", c), "x1y1", "linespoints pt 7"});
  }
  spec.panels.push_back(panel);
  try {
    RenderPlot(spec);
    result.plot_path = spec.output_path;
  } catch (const std::runtime_error& e) {
    result.plot_error = e.what();
  }
}

}  // namespace

SweepResult RunSweep(const Scenario& base_in, const SweepOptions& options) {
  ValidateGrid(base_in, options.axes);
  if (options.shard.count < 1 || options.shard.index >= options.shard.count) {
    ThrowConfigError("--shard", fmt::format("{}/{}", options.shard.index, options.shard.count), "i must be in [0, n - 1]");
  }
  const std::size_t total = GridSize(options.axes);
  const auto indices = ShardIndices(total, options.shard);
  SweepResult result;
  Scenario base = base_in;
  if (!options.calibrate_each) {
    result.tau_dt_s = ResolveDeadTime(base);
    base.tau_dt_given = true;  // one calibration for every run
  } else {
    result.tau_dt_s = std::nan("");
  }
  namespace fs = std::filesystem;
  fs::create_directories(options.out_dir);
  const std::string stem =
      (fs::path(options.out_dir) /
       (options.shard.count == 1 ? std::string("sweep")
                                 : fmt::format("sweep-shard-{}-of-{}", options.shard.index, options.shard.count)))
          .string();
  unsigned jobs = options.jobs ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, std::max<std::size_t>(1, indices.size())));

  result.rows.assign(indices.size(), nlohmann::json());
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mu;
  const auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= indices.size()) return;
      const std::size_t index = indices[k];
      const auto point = GridPoint(options.axes, index);
      nlohmann::json row = {{"index", index}, {"settings", nlohmann::json::object()},
                            {"metrics", nlohmann::json::object()}, {"error", ""}};
      for (std::size_t a = 0; a < options.axes.size(); ++a) {
        row["settings"][options.axes[a].key] = point[a].substr(options.axes[a].key.size() + 1);
      }
      const auto t0 = std::chrono::steady_clock::now();
      try {
        Scenario sc = base;
        ApplySettings(sc, point);
        RunOptions ro;
        ro.out_dir = (fs::path(options.out_dir) / fmt::format("run-{}", index)).string();
        ro.plots = false;
        const RunOutput out = RunScenario(sc, ro);
        row["metrics"] = out.doc["metrics"];
        row["tau_dt_s"] = out.doc["config"].contains("tau_dt_s") ? out.doc["config"]["tau_dt_s"] : nlohmann::json();
      } catch (const std::exception& e) {
        row["error"] = e.what();
      }
      if (!row.contains("tau_dt_s") || row["tau_dt_s"].is_null()) {
        row["tau_dt_s"] = options.calibrate_each ? nlohmann::json() : nlohmann::json(result.tau_dt_s);
      }
      row["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::lock_guard<std::mutex> lock(mu);
      result.rows[k] = std::move(row);
      ++done;
      if (options.progress) options.progress(done, indices.size(), result.rows[k]);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned j = 0; j < jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  result.csv_path = stem + ".csv";
  {
    std::ofstream f(result.csv_path);
    f << SweepCsv(options.axes, result.rows);
    if (!f) throw std::runtime_error("cannot write " + result.csv_path);
  }
  if (options.plots && !result.rows.empty()) {
    std::string metric = options.plot_metric;
    if (metric.empty()) {
      const auto cols = MetricColumns(result.rows);
      for (const auto& c : cols) {
        if (c == "rms_angle_error_deg") metric = c;
      }
      for (const auto& r : result.rows) {
        if (!metric.empty()) break;
        for (const auto& [k, v] : r["metrics"].items()) {
          if (v.is_number()) {
            metric = k;
            break;
          }
        }
      }
    }
    if (metric.empty()) {
      result.plot_error = "no plot: no run has a numeric metric";
    } else {
      Plot(options.axes, result.rows, metric, stem, result);
    }
  }
  return result;
}

}  // namespace ehsteer::experiments
