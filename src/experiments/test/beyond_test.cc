// The "beyond the thesis" pairs compare controllers only: each scenarios/beyond copy must hold
// the same twin, target, seeds and metrics as its thesis scenario (issue 12: same twin, same
// scenarios, same seeds).
#include "experiments/beyond.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "experiments/runner.h"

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
  // The delay-compensated tracker's pairs change the law and its own keys only.
  static const std::set<std::string> kTracker = {"tracker.law", "tracker.prediction_s", "tracker.max_bandwidth_rad_s",
                                                 "tracker.crab_window_s"};
  return key == "name" || key == "description" || key.rfind("controller.", 0) == 0 || kEpsController.count(key) > 0 ||
         kTracker.count(key) > 0;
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
      if (a[i].key == "controller.kind" || a[i].key == "eps.controller_kind" || a[i].key == "tracker.law") {
        ++controller_changes;
      }
    }
    EXPECT_EQ(controller_changes, 1);
    EXPECT_EQ(thesis.repetitions, beyond.repetitions);
  }
}

TEST(BeyondTest, ThesisScenariosKeepTheThesisControllers) {
  for (const auto& row : BeyondRows()) {
    if (row.thesis_file.rfind("thesis/", 0) != 0) continue;  // the 10 km/h line has no thesis file
    const Scenario thesis = LoadScenario(kScenarios + "/" + row.thesis_file);
    EXPECT_EQ(thesis.sim.ecu.controller.kind, control::ControllerKind::kThesis) << row.thesis_file;
    EXPECT_EQ(thesis.sim.ecu.controller.direction, control::DirectionDetection::kThesis) << row.thesis_file;
    EXPECT_EQ(thesis.sim.eps.controller.kind, control::EpsControllerKind::kPid) << row.thesis_file;
  }
}

TEST(BeyondTest, PlanLoadsEveryFileOnceWithTheImpulseCountsScenarios) {
  const BeyondPlan plan = PlanBeyond(kScenarios, {});
  ASSERT_EQ(plan.files.size(), plan.scenarios.size());
  const std::set<std::string> distinct(plan.files.begin(), plan.files.end());
  EXPECT_EQ(distinct.size(), plan.files.size());
  for (const auto& row : plan.rows) {
    EXPECT_EQ(distinct.count(row.thesis_file), 1U) << row.thesis_file;
    EXPECT_EQ(distinct.count(row.beyond_file), 1U) << row.beyond_file;
  }
  EXPECT_EQ(distinct.count("thesis/path-test2-ehpv.toml"), 1U);
  EXPECT_EQ(distinct.count("beyond/path-test2-smith.toml"), 1U);
}

// The report takes the thesis rule's and the Smith predictor's impulse counts from their rows'
// runs: a run's first repetition must record what CountImpulses counts on its own.
TEST(BeyondTest, ARunRecordsTheImpulsesCountImpulsesCounts) {
  for (const char* file : {"thesis/path-test2-ehpv.toml", "beyond/path-test2-smith.toml"}) {
    SCOPED_TRACE(file);
    Scenario sc = LoadScenario(kScenarios + "/" + file, {"duration_s=30", "repetitions=2"});
    RunOptions ro;
    ro.out_dir = testing::TempDir() + "/beyond-impulses-" + std::to_string(::getpid());
    ro.plots = false;
    const BeyondRun run = ToBeyondRun(RunScenario(sc, ro).doc);
    const std::uint64_t alone = CountImpulses(sc);
    EXPECT_GT(alone, 0U);  // else the comparison proves nothing
    EXPECT_EQ(run.first_impulses, alone);
    std::filesystem::remove_all(ro.out_dir);
  }
}

// ReportBeyond scores what it is given: no run of its own (reproduce hands it its own runs).
TEST(BeyondTest, ReportScoresTheGivenRunsAndNamesTheFirstFailure) {
  const BeyondPlan plan = PlanBeyond(kScenarios, {});
  std::vector<BeyondRun> runs(plan.files.size());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const bool thesis = plan.files[k].rfind("thesis/", 0) == 0 || plan.files[k] == "beyond/path-line-10kmh-ehpv.toml";
    const double v = thesis ? 1.0 : 0.4;  // every new controller at 40 % of the thesis one
    runs[k].metrics = {{"rms_angle_error_deg", v}, {"rms_tracking_error_straight_m", 0.01 * v},
                       {"rms_tracking_error_curve_m", 0.1 * v}};
    runs[k].metrics_spread = {{"rms_angle_error_deg", 0.01}, {"rms_tracking_error_straight_m", nullptr},
                              {"rms_tracking_error_curve_m", nullptr}};
  }
  const auto failing = std::find(plan.files.begin(), plan.files.end(), "beyond/hil-sine-smith.toml");
  ASSERT_NE(failing, plan.files.end());
  runs[static_cast<std::size_t>(failing - plan.files.begin())].error = "the simulation diverged";
  // The thesis rule's and the Smith predictor's impulses come from their rows' first repetitions.
  runs[static_cast<std::size_t>(std::find(plan.files.begin(), plan.files.end(), "thesis/path-test2-ehpv.toml") -
                                plan.files.begin())]
      .first_impulses = 215;
  runs[static_cast<std::size_t>(std::find(plan.files.begin(), plan.files.end(), "beyond/path-test2-smith.toml") -
                                plan.files.begin())]
      .first_impulses = 63;
  BeyondImpulses impulses;
  impulses.hysteresis = 85;
  impulses.error = "no ECU";
  const std::string out_dir = testing::TempDir() + "/beyond-report-test";
  std::ostringstream out;
  const BeyondResult res = ReportBeyond(plan, runs, impulses, out_dir, out);
  ASSERT_EQ(res.rows.size(), plan.rows.size());
  for (const auto& r : res.rows) {
    SCOPED_TRACE(r.what);
    if (r.beyond_file == "beyond/hil-sine-smith.toml") {
      EXPECT_EQ(r.error, "the simulation diverged");
      EXPECT_FALSE(r.met);
      continue;
    }
    EXPECT_TRUE(r.error.empty());
    EXPECT_NEAR(r.beyond / r.thesis, 0.4, 1e-12);
    if (r.absolute_target == 0.0) {
      EXPECT_DOUBLE_EQ(r.target, 0.5 * r.thesis);
      EXPECT_TRUE(r.met);
    }
  }
  // Each count stands on its own: a failed one is named and printed as failed, never as 0.
  EXPECT_EQ(res.impulses_thesis, std::optional<std::uint64_t>(215));
  EXPECT_FALSE(res.impulses_hysteresis.has_value());
  EXPECT_EQ(res.impulses_smith, std::optional<std::uint64_t>(63));
  EXPECT_NE(out.str().find("impulse count failed (hysteresis): no ECU"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("thesis rule 215, hysteresis (thesis controller) failed, smith 63"), std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("FAILED: the simulation diverged  NOT MET"), std::string::npos) << out.str();
  std::filesystem::remove_all(out_dir);
}

}  // namespace
}  // namespace ehsteer::experiments
