// The path tracker's gains by a stated rule (docs/system.md 9: the thesis gives none; docs/field.md).
//
// Rule: on the EHPV scenario given (the thesis's Test 2 line at 5.5 km/h), over a grid of the
// chained form's error dynamics y'' + Kd y' + Kp y = 0 (per metre travelled), written as
// Kp = w^2 and Kd = 2 zeta w:
//   1. run the scenario as it is (all its repetitions) and take the mean RMS straight-line
//      tracking error (docs/system.md 10);
//   2. run it once more starting `offset_m` to the left of the line and take the overshoot: the
//      largest excursion to the right of the line;
//   3. the chosen gains have the least mean RMS among the grid points whose overshoot is at most
//      max_overshoot_frac x offset_m (none admissible: no choice, an error).
// The EHPV only: the EPS is then run with the same tracker and gains, untuned.
#pragma once

#include <optional>
#include <vector>

#include "experiments/scenario.h"

namespace ehsteer::experiments {

struct TrackerTuneOptions {
  std::vector<double> omega_rad_per_m = {0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0};
  std::vector<double> zeta = {0.7, 1.0, 1.4};
  double offset_m = 2.0;
  double max_overshoot_frac = 0.1;
  void Validate() const;
};

struct TrackerTunePoint {
  double omega_rad_per_m = 0.0;
  double zeta = 0.0;
  double kp_per_m2 = 0.0;
  double kd_per_m = 0.0;
  double rms_straight_m = 0.0;  ///< mean over the repetitions
  double overshoot_m = 0.0;     ///< after the initial offset, to the other side of the line
  bool admissible = false;
};

struct TrackerTuneResult {
  std::vector<TrackerTunePoint> points;
  std::optional<std::size_t> best;  ///< index into points
};

/// Runs the grid on `scenario` (a field scenario with a path, system = "ehpv", chained-form
/// law). Throws ConfigError for another scenario or bad options.
TrackerTuneResult TuneTracker(const Scenario& scenario, const TrackerTuneOptions& options = {});

}  // namespace ehsteer::experiments
