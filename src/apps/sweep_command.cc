#include "apps/sweep_command.h"

#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/error.h"
#include "experiments/scenario.h"
#include "experiments/sweep.h"

namespace ehsteer::apps {

SweepCommand::SweepCommand(CLI::App& app) {
  cmd_ = app.add_subcommand("sweep", "run the cartesian grid of --set overrides of a scenario, one CSV row per run");
  cmd_->add_option("file", file_, "scenario TOML file")->required();
  cmd_->add_option("--grid", grids_, "an axis: key=v1,v2,... (repeatable; values as in --set)")->required();
  cmd_->add_option("--set", sets_, "override a key of the base scenario (every run)");
  cmd_->add_option("--jobs", jobs_, "threads (default: every core)");
  cmd_->add_option("--shard", shard_, "run only the runs with index % n == i (i/n, default 0/1)");
  cmd_->add_option("--out", out_dir_, "output folder (default: out/sweep)");
  cmd_->add_option("--metric", metric_, "metric to plot (default: rms_angle_error_deg)");
  cmd_->add_flag("--calibrate-each", calibrate_each_,
                 "identify tau_DT for every run (default: once, on the base scenario)");
  cmd_->add_flag("--no-plot", no_plot_, "write the CSV only");
}

bool SweepCommand::Selected() const { return cmd_->parsed(); }

int SweepCommand::Run(std::ostream& out, std::ostream& err) const {
  using namespace experiments;
  Scenario base = LoadScenario(file_, sets_);
  SweepOptions o;
  for (const auto& g : grids_) o.axes.push_back(ParseGridAxis(g));
  o.shard = ParseShard(shard_);
  if (jobs_ > 4096) ThrowConfigError("--jobs", std::to_string(jobs_), "at most 4096 threads");
  o.jobs = jobs_;
  o.out_dir = out_dir_;
  o.plot_metric = metric_;
  o.plots = !no_plot_;
  o.calibrate_each = calibrate_each_;
  const std::string shown = metric_.empty() ? "rms_angle_error_deg" : metric_;
  o.progress = [&err, &o, shown](std::size_t done, std::size_t total, const nlohmann::json& row) {
    std::string settings;
    for (const auto& a : o.axes) settings += fmt::format(" {}={}", a.key, row["settings"].value(a.key, ""));
    std::string what;
    if (!row["error"].get<std::string>().empty()) {
      what = "FAILED: " + row["error"].get<std::string>();
    } else {
      const auto it = row["metrics"].find(shown);
      what = it != row["metrics"].end() && it->is_number() ? fmt::format("{} = {:.4g}", shown, it->get<double>())
                                                           : "done";
    }
    err << fmt::format("[{}/{}] run {}:{} -> {} ({:.1f} s)\n", done, total, row["index"].get<std::size_t>(),
                       settings, Printable(what), row["wall_s"].get<double>())
        << std::flush;
  };
  ValidateGrid(base, o.axes);
  const std::size_t total = GridSize(o.axes);
  const auto mine = ShardIndices(total, o.shard);
  err << fmt::format("sweep {}: {} runs in the grid, {} in shard {}/{}\n", file_, total, mine.size(), o.shard.index,
                     o.shard.count);
  const SweepResult r = RunSweep(base, o);
  int failed = 0;
  for (const auto& row : r.rows) failed += row["error"].get<std::string>().empty() ? 0 : 1;
  if (!calibrate_each_) out << fmt::format("tau_DT (one calibration, on the base scenario): {:.3f} s\n", r.tau_dt_s);
  out << "wrote " << r.csv_path << "\n";
  if (!r.plot_path.empty()) out << "wrote " << r.plot_path << "\n";
  if (!r.plot_error.empty()) out << "plot: " << Printable(r.plot_error) << "\n";
  out << fmt::format("{} runs, {} failed\n", r.rows.size(), failed);
  return failed ? 1 : 0;
}

}  // namespace ehsteer::apps
