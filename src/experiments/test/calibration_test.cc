// The calibration the twin must show (issue 2, section 7; SYSTEM.md 5), on the very scenario
// files `ehsteer reproduce` runs. Tolerances are the where it gives them.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "experiments/identify.h"
#include "experiments/runner.h"
#include "experiments/scenario.h"
#include "plant/geometry.h"
#include "plant/load.h"

namespace ehsteer::experiments {
namespace {

std::string ScenarioPath(const std::string& name) {
  return std::string(EHSTEER_SOURCE_DIR) + "/scenarios/thesis/" + name + ".toml";
}

nlohmann::json MetricsOf(const std::string& name) {
  Scenario s = LoadScenario(ScenarioPath(name));
  ResolveDeadTime(s);
  ResolveLoadOrifice(s);
  return ComputeMetrics(s, sim::RunSimulation(s.sim));
}

TEST(CalibrationTest, EpsStepMatchesTheTractorMeasurement) {
  const auto m = MetricsOf("step-eps");
  EXPECT_NEAR(m["first_motion_s"].get<double>(), 0.42, 0.1);
  EXPECT_NEAR(m["settle_s"].get<double>(), 1.5, 0.3);
  EXPECT_NEAR(m["steady_state_error_pct"].get<double>(), 10.0, 4.0);
}

TEST(CalibrationTest, EhpvStepMatchesTheTractorMeasurement) {
  const auto m = MetricsOf("step-ehpv");
  EXPECT_NEAR(m["first_motion_s"].get<double>(), 0.2, 0.07);
  EXPECT_NEAR(m["settle_s"].get<double>(), 0.7, 0.15);
}

TEST(CalibrationTest, HilSineStallShrinksWithTheStaticFrictionImpulse) {
  const auto db = MetricsOf("hil-sine-p-dt-db");
  const auto sf = MetricsOf("hil-sine-p-dt-db-sf");
  const double stall_db = db["mean_stall_after_reversal_s"].get<double>();
  const double stall_sf = sf["mean_stall_after_reversal_s"].get<double>();
  EXPECT_NEAR(stall_db, 0.35, 0.1);
  EXPECT_NEAR(stall_sf, 0.2, 0.1);
  EXPECT_LT(stall_sf, stall_db);
}

// The HIL load is set as the thesis set it (SYSTEM.md 4.4): the orifice law turns the sine's own
// peak piston speed into the scenario's load. That sizing is an input, checked exactly here; the
// force the cylinder then feels (spikes when it catches up after a stall) is a prediction.
TEST(CalibrationTest, HilOrificeIsSizedFromTheSinesPeakPistonSpeed) {
  for (double peak : {1200.0, 2300.0}) {
    Scenario s = LoadScenario(ScenarioPath("hil-sine-load-" + std::to_string(static_cast<int>(peak))));
    const double area_m2 = ResolveLoadOrifice(s) * 1e-6;
    const double k = plant::HilLoadCoefficient(s.sim.plant.hil_load, s.sim.plant.oil.density_kg_m3, area_m2);
    const double v_peak = s.sim.target.PeakRateDegS() / plant::AngleRateDegPerM(s.sim.plant.geometry, 0.0);
    EXPECT_NEAR(k * v_peak * v_peak, peak, 1e-6 * peak);
  }
}

// Fitted: the meter-in area table was derived from the thesis fit at 19.3 L/min (docs/plant.md),
// so the 19.3 L/min rates and refit are a regression guard. Predicted by the PVP and pump model:
// 14.5 L/min close to 19.3, and 9.5 L/min capped by the pump flow.
TEST(CalibrationTest, ValveRateFollowsTheThesisFitAt19LpmAndDropsAt9Lpm) {
  const sim::SimConfig base;
  const auto v19 = IdentifyValve(base, 19.3);
  const auto v14 = IdentifyValve(base, 14.5);
  const auto v9 = IdentifyValve(base, 9.5);
  for (std::size_t i = 0; i < v19.points.size(); ++i) {
    const double sp = v19.points[i].setpoint;
    ASSERT_TRUE(v19.points[i].rate_deg_s) << sp;
    const double fit = std::log(sp / 32.569) / 0.0408;
    EXPECT_NEAR(*v19.points[i].rate_deg_s, fit, 0.1 * fit + 0.5) << "set-point " << sp;
    EXPECT_NEAR(*v14.points[i].rate_deg_s, *v19.points[i].rate_deg_s, 0.05 * fit + 0.2) << sp;
  }
  EXPECT_NEAR(v19.fit.a, 32.569, 0.15 * 32.569);
  EXPECT_NEAR(v19.fit.b_per_deg_s, 0.0408, 0.15 * 0.0408);
  EXPECT_GT(v19.fit.r2, 0.97);
  EXPECT_LT(*v9.points.back().rate_deg_s, 0.85 * *v19.points.back().rate_deg_s);
}

}  // namespace
}  // namespace ehsteer::experiments
