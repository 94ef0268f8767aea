#include "experiments/tune_tracker.h"

#include <algorithm>
#include <cmath>
#include <span>

#include <fmt/format.h>

#include "common/error.h"
#include "experiments/runner.h"
#include "guidance/tracking_error.h"

namespace ehsteer::experiments {

void TrackerTuneOptions::Validate() const {
  if (omega_rad_per_m.empty()) ThrowConfigError("--omega", "(none)", "give at least one value");
  if (zeta.empty()) ThrowConfigError("--zeta", "(none)", "give at least one value");
  for (double w : omega_rad_per_m) RequireInRange("--omega", w, 1e-3, 10.0);
  for (double z : zeta) RequireInRange("--zeta", z, 0.05, 10.0);
  RequireInRange("--offset-m", offset_m, 0.01, 10.0);
  RequireInRange("--max-overshoot", max_overshoot_frac, 0.0, 10.0);
}

TrackerTuneResult TuneTracker(const Scenario& scenario, const TrackerTuneOptions& options) {
  options.Validate();
  const auto& f = scenario.sim.field;
  if (!f.enabled || f.path.kind == sim::PathKind::kNone) {
    ThrowConfigError("path.kind", "none", "tune-tracker needs a field scenario with a path (e.g. Test 2)");
  }
  if (scenario.sim.system != sim::SteeringSystem::kEhpv) {
    ThrowConfigError("system", "\"eps\"", "the tracker-gain rule tunes on the EHPV only (system = \"ehpv\")");
  }
  if (f.tracker.law != ecu::TrackingLaw::kChainedForm) {
    ThrowConfigError("tracker.law", "(not chained_form)", "the rule sets the chained form's Kp and Kd");
  }
  Scenario base = scenario;
  ResolveDeadTime(base);  // once: it does not depend on the tracker
  const guidance::Path path = sim::BuildPath(base.sim.field);
  TrackerTuneResult result;
  for (double w : options.omega_rad_per_m) {
    for (double z : options.zeta) {
      TrackerTunePoint pt;
      pt.omega_rad_per_m = w;
      pt.zeta = z;
      pt.kp_per_m2 = w * w;
      pt.kd_per_m = 2.0 * z * w;
      Scenario sc = base;
      sc.sim.field.tracker.chained_form.kp_per_m2 = pt.kp_per_m2;
      sc.sim.field.tracker.chained_form.kd_per_m = pt.kd_per_m;
      double sum = 0.0;
      for (int i = 0; i < sc.repetitions; ++i) {
        const sim::SimConfig c = RepetitionConfig(sc, i);
        const auto r = sim::RunSimulation(c);
        sum += ComputeMetrics(sc, r, &path)["rms_tracking_error_straight_m"].get<double>();
      }
      pt.rms_straight_m = sum / sc.repetitions;
      sim::SimConfig c = RepetitionConfig(sc, 0);
      c.field.initial_lateral_m = options.offset_m;
      const auto r = sim::RunSimulation(c);
      const auto te = guidance::ComputeTrackingError(path, r.series.x_m, r.series.y_m);
      double over = 0.0;
      for (double e : te.errors_m) over = std::max(over, -e);  // right of the line: past it
      pt.overshoot_m = over;
      pt.admissible = over <= options.max_overshoot_frac * options.offset_m;
      result.points.push_back(pt);
    }
  }
  for (std::size_t i = 0; i < result.points.size(); ++i) {
    const auto& p = result.points[i];
    if (p.admissible && (!result.best || p.rms_straight_m < result.points[*result.best].rms_straight_m)) {
      result.best = i;
    }
  }
  return result;
}

}  // namespace ehsteer::experiments
