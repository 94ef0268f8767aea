// Step-size convergence of the twin on the thesis's HIL sine with the full controller
// (scenarios/thesis/hil-sine-p-dt-db-sf.toml, issue 8 "Done when"): the scenario file as
// `ehsteer reproduce` runs it, at the plant step and at half of it. tau_DT is identified once, at
// the default step, and held, so the two runs differ in the plant step alone. Deterministic (seeded
// sensor noise, integer-nanosecond time), not timed.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "experiments/runner.h"
#include "experiments/scenario.h"
#include "sim/hil_simulation.h"

namespace ehsteer::experiments {
namespace {

// The bound: a step that resolves the dynamics moves the headline figure by less than 2 %.
constexpr double kMaxRelativeRmsChange = 0.02;

double RmsAtStep(Scenario s, double plant_step_s) {
  s.sim.plant_step_s = plant_step_s;
  const sim::SimResult r = sim::RunSimulation(s.sim);
  return ComputeMetrics(s, r)["rms_angle_error_deg"].get<double>();
}

TEST(PlantStepTest, HalvingThePlantStepMovesTheHilSineRmsByLessThanTwoPercent) {
  Scenario s = LoadScenario(std::string(EHSTEER_SOURCE_DIR) + "/scenarios/thesis/hil-sine-p-dt-db-sf.toml");
  ResolveDeadTime(s);
  const double step_s = s.sim.plant_step_s;
  const double coarse = RmsAtStep(s, step_s);
  const double fine = RmsAtStep(s, 0.5 * step_s);
  ASSERT_GT(fine, 0.0);
  EXPECT_LT(std::fabs(coarse - fine) / fine, kMaxRelativeRmsChange)
      << "RMS at " << step_s << " s: " << coarse << " deg, at " << 0.5 * step_s << " s: " << fine << " deg";
}

}  // namespace
}  // namespace ehsteer::experiments
