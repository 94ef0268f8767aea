// The "beyond the thesis" pairs compare controllers only: each scenarios/beyond copy must hold
// the same twin, target, seeds and metrics as its thesis scenario (issue 12: same twin, same
// scenarios, same seeds).
#include "experiments/beyond.h"

#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>

namespace ehsteer::experiments {
namespace {

const std::string kScenarios = std::string(EHSTEER_SOURCE_DIR) + "/scenarios";

bool IsControllerKey(const std::string& key) {
  // What a beyond copy may change: its name and text, the controller, the EPS module's
  // controller (not the EPS plant keys, which share the eps. prefix).
  static const std::set<std::string> kEpsController = {
      "eps.controller_kind",     "eps.predict_horizon_s",       "eps.predict_filter_s",
      "eps.predict_accel",       "eps.deadband_column_deg",     "eps.direction_min_band_deg",
      "eps.direction_noise_factor", "eps.direction_noise_time_s"};
  return key == "name" || key == "description" || key.rfind("controller.", 0) == 0 || kEpsController.count(key) > 0;
}

TEST(BeyondTest, EveryPairDiffersFromItsThesisScenarioOnlyInTheController) {
  for (const auto& row : BeyondRows()) {
    SCOPED_TRACE(row.beyond_file);
    Scenario thesis = LoadScenario(kScenarios + "/" + row.thesis_file);
    Scenario beyond = LoadScenario(kScenarios + "/" + row.beyond_file);
    const auto a = ListKeys(thesis);
    const auto b = ListKeys(beyond);
    ASSERT_EQ(a.size(), b.size());
    int controller_changes = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].key, b[i].key);
      if (a[i].value == b[i].value) continue;
      EXPECT_TRUE(IsControllerKey(a[i].key)) << a[i].key << ": " << a[i].value << " -> " << b[i].value;
      if (a[i].key == "controller.kind" || a[i].key == "eps.controller_kind") ++controller_changes;
    }
    EXPECT_EQ(controller_changes, 1);
    EXPECT_EQ(thesis.repetitions, beyond.repetitions);
  }
}

TEST(BeyondTest, ThesisScenariosKeepTheThesisControllers) {
  for (const auto& row : BeyondRows()) {
    const Scenario thesis = LoadScenario(kScenarios + "/" + row.thesis_file);
    EXPECT_EQ(thesis.sim.ecu.controller.kind, control::ControllerKind::kThesis) << row.thesis_file;
    EXPECT_EQ(thesis.sim.ecu.controller.direction, control::DirectionDetection::kThesis) << row.thesis_file;
    EXPECT_EQ(thesis.sim.eps.controller.kind, control::EpsControllerKind::kPid) << row.thesis_file;
  }
}

}  // namespace
}  // namespace ehsteer::experiments
