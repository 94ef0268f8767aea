#include "plant/pump.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/test/tolerances.h"
#include "common/units.h"

namespace ehsteer::plant {
namespace {

/// The pump speed, given rounded to 0.1 rpm
constexpr double kPumpSpeedTolRpm = 0.1;
/// Pressures of 1e5..1.4e7 Pa from the supply solve: 1 Pa, far below any physical effect
constexpr double kSupplyPressureTolPa = 1.0;
/// The inlet flow against the orifice law at the solved pressure: the solve's rounding (1e-8 of the flow)
constexpr double kOrificeLawTolM3s = 1e-12;

constexpr double kRelief = 140e5;
// Edge conductance Cd A sqrt(2/rho) of a 3 mm2 opening (Cd 0.70, 870 kg/m3).
const double kEdge = 0.70 * 3e-6 * std::sqrt(2.0 / 870.0);

TEST(PumpTest, GearPumpLosesFlowInProportionToPressureAndFluidity) {
  PumpParams p;
  const double ideal = LpmToM3s(19.3);
  EXPECT_DOUBLE_EQ(GearPumpFlow(p, ideal, 0.0, 1.0), ideal);
  const double at100 = ideal - GearPumpFlow(p, ideal, 100e5, 1.0);
  EXPECT_NEAR(at100, p.leakage_m3_s_pa * 100e5, test::kFlowRoundOffTolM3s);
  // Hot oil (half the viscosity) leaks twice as much.
  EXPECT_NEAR(ideal - GearPumpFlow(p, ideal, 100e5, 2.0), 2.0 * at100, test::kFlowRoundOffTolM3s);
  EXPECT_NEAR(GearPumpSpeedRpm(p, 19.3), 2144.4, kPumpSpeedTolRpm);  // 19.3 L/min / 9 cc/rev
}

TEST(PumpTest, NeutralPressureFollowsTheBypassLineWithTheDownstreamPressureAdded) {
  PvpParams pvp;
  const auto s = SolveOpenCentreSupply(pvp, LpmToM3s(19.3), 0.0, 30e5, 1e5, kRelief, false, 7.3e5);
  EXPECT_EQ(s.q_in_m3_s, 0.0);
  EXPECT_DOUBLE_EQ(s.q_bypass_m3_s, LpmToM3s(19.3));
  EXPECT_EQ(s.p_ls_pa, 0.0);  // LS drained with the spool in neutral
  EXPECT_NEAR(s.p_pump_pa, 1e5 + pvp.neutral_pressure_pa + pvp.neutral_slope_pa_per_lpm * 19.3, kSupplyPressureTolPa);
}

TEST(PumpTest, UncompensatedSectionSeesTheMarginThatRisesWithTheBypassFlow) {
  PvpParams pvp;
  const auto s = SolveOpenCentreSupply(pvp, LpmToM3s(19.3), kEdge, 20e5, 1e5, kRelief, false, 7.3e5);
  const double q_bp_lpm = M3sToLpm(s.q_bypass_m3_s);
  const double margin = pvp.margin_pa + pvp.margin_slope_pa_per_lpm * q_bp_lpm;
  EXPECT_NEAR(s.p_pump_pa - s.p_ls_pa, margin, kSupplyPressureTolPa);  // PVP law
  EXPECT_NEAR(s.q_in_m3_s, kEdge * std::sqrt(margin), kOrificeLawTolM3s);  // orifice law
  EXPECT_NEAR(s.q_in_m3_s + s.q_bypass_m3_s, LpmToM3s(19.3), test::kFlowRoundOffTolM3s);  // continuity
  // Less pump flow, less surplus, smaller margin: the same opening meters less.
  const auto low = SolveOpenCentreSupply(pvp, LpmToM3s(9.5), kEdge, 20e5, 1e5, kRelief, false, 7.3e5);
  EXPECT_LT(low.q_in_m3_s, s.q_in_m3_s);
}

// A load below the orbitrol's supply pressure: the bypass to the orbitrol, not the margin, sets
// the pump pressure (the neutral branch of the max()).
TEST(PumpTest, ALightLoadSeesTheDownstreamPressurePlusTheNeutralDrop) {
  PvpParams pvp;
  const double p_down = 5e5, p_load = 1e5;
  const auto s = SolveOpenCentreSupply(pvp, LpmToM3s(19.3), kEdge, p_load, p_down, kRelief, false, 7.3e5);
  const double q_bp_lpm = M3sToLpm(s.q_bypass_m3_s);
  const double p_neutral = p_down + pvp.neutral_pressure_pa + pvp.neutral_slope_pa_per_lpm * q_bp_lpm;
  EXPECT_NEAR(s.p_pump_pa, p_neutral, kSupplyPressureTolPa);
  EXPECT_GT(s.p_pump_pa - p_load, pvp.margin_pa + pvp.margin_slope_pa_per_lpm * q_bp_lpm);
  EXPECT_NEAR(s.q_in_m3_s, kEdge * std::sqrt(p_neutral - p_load), kOrificeLawTolM3s);
}

TEST(PumpTest, MeterInIsLimitedByThePumpFlowAndTheBypassCloses) {
  PvpParams pvp;
  const auto s = SolveOpenCentreSupply(pvp, LpmToM3s(2.0), kEdge, 20e5, 1e5, kRelief, false, 7.3e5);
  EXPECT_DOUBLE_EQ(s.q_in_m3_s, LpmToM3s(2.0));
  EXPECT_EQ(s.q_bypass_m3_s, 0.0);
  EXPECT_LT(s.p_pump_pa - s.p_ls_pa, pvp.margin_pa);  // below the margin: the spool sets p_P
}

TEST(PumpTest, ReliefCapsThePumpPressureAndTheMeteredFlow) {
  PvpParams pvp;
  const auto s = SolveOpenCentreSupply(pvp, LpmToM3s(19.3), kEdge, kRelief - 2e5, 1e5, kRelief, false, 7.3e5);
  EXPECT_NEAR(s.p_pump_pa, kRelief, kSupplyPressureTolPa);
  EXPECT_NEAR(s.q_in_m3_s, kEdge * std::sqrt(2e5), kOrificeLawTolM3s);
}

TEST(PumpTest, CompensatedSectionHoldsItsDropWhateverThePumpFlow) {
  PvpParams pvp;
  const auto hi = SolveOpenCentreSupply(pvp, LpmToM3s(19.3), kEdge, 20e5, 1e5, kRelief, true, 7.3e5);
  const auto lo = SolveOpenCentreSupply(pvp, LpmToM3s(9.5), kEdge, 20e5, 1e5, kRelief, true, 7.3e5);
  EXPECT_NEAR(hi.q_in_m3_s, kEdge * std::sqrt(7.3e5), kOrificeLawTolM3s);
  EXPECT_NEAR(lo.q_in_m3_s, hi.q_in_m3_s, kOrificeLawTolM3s);
  EXPECT_GT(hi.p_pump_pa - hi.p_ls_pa, 7.3e5);  // the rest of the margin is across the compensator
}

TEST(PumpTest, BadParametersNameTheirKey) {
  PvpParams pvp;
  pvp.margin_pa = -1.0;
  EXPECT_THROW(
      {
        try {
          pvp.Validate();
        } catch (const ConfigError& e) {
          EXPECT_NE(std::string(e.what()).find("pvp.margin_pa"), std::string::npos);
          throw;
        }
      },
      ConfigError);
  PumpParams p;
  p.displacement_cc_rev = 0.0;
  EXPECT_THROW(p.Validate(), ConfigError);
}

}  // namespace
}  // namespace ehsteer::plant
