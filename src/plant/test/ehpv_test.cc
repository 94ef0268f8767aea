#include "plant/ehpv.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::plant {
namespace {

/// The spool's travel time against the datasheet's delay + travel: the first-order loop's tail
constexpr double kTravelTimeTolS = 0.03;
/// Pressures of 1e5..1.4e7 Pa from the supply solve: 1 Pa, far below any physical effect
constexpr double kSupplyPressureTolPa = 1.0;
/// A compensated flow that does not depend on the load: 1e-9 m^3/s (1e-5 of 19.3 L/min)
constexpr double kSameFlowTolM3s = 1e-9;
/// All the pump flow through a fully open spool: rounding of the flow split
constexpr double kAllPumpFlowTolM3s = 1e-12;
/// The compensated over uncompensated flow against sqrt(dp_c / margin): the orifice law's laminar blend
constexpr double kCompensatorRatioTol = 1e-3;

constexpr double kDt = 1e-4;
constexpr TimeNs kDtNs = 100'000;

// Time for the spool to go from `from` to within 1 % of `command`.
double TravelTime(Ehpv& v, double command, TimeNs& now) {
  const TimeNs start = now;
  while (std::fabs(v.spool() - command) > 0.01 && now - start < kNsPerS) {
    v.Step(command, false, now, kDt);
    now += kDtNs;
  }
  return ToSeconds(now - start);
}

TEST(EhpvTest, SpoolTravelTimesFollowTheDatasheet) {
  EhpvParams p;
  p.hysteresis_frac = 0.0;
  Ehpv v(p);
  TimeNs now = 0;
  const double out = TravelTime(v, 1.0, now);
  EXPECT_NEAR(out, p.reaction_delay_s + p.neutral_to_full_s, kTravelTimeTolS);
  const double back = TravelTime(v, 0.0, now);
  EXPECT_NEAR(back, p.reaction_delay_s + p.full_to_neutral_s, kTravelTimeTolS);
}

TEST(EhpvTest, NoFlowInsideTheOverlap) {
  Ehpv v{EhpvParams{}};
  v.set_spool(30.0 / 250.0);
  Oil oil{OilParams{}};
  const auto f = v.Flows(oil, LpmToM3s(19.3), 10e5, 10e5, 0.0, 1e5, 140e5);
  EXPECT_EQ(f.q_pump_used_m3_s, 0.0);
  EXPECT_LT(std::fabs(f.q_a_m3_s), 1e-6);
}

// The PVP raises the pump pressure with the load-sensing pressure: while the pump has flow to
// spare, even the uncompensated section sees the same margin, so the load does not change Q_in.
TEST(EhpvTest, LoadSensingKeepsTheMeteredFlowWhileThePumpHasFlowToSpare) {
  Ehpv v{EhpvParams{}};
  v.set_spool(0.6);
  Oil oil{OilParams{}};
  const auto light = v.Flows(oil, LpmToM3s(19.3), 5e5, 2e5, 0.0, 1e5, 140e5);
  const auto heavy = v.Flows(oil, LpmToM3s(19.3), 60e5, 2e5, 0.0, 1e5, 140e5);
  EXPECT_NEAR(light.q_pump_used_m3_s, heavy.q_pump_used_m3_s, kSameFlowTolM3s);
  EXPECT_NEAR(heavy.supply_pressure_pa - light.supply_pressure_pa, 55e5, kSupplyPressureTolPa);  // p_P follows p_LS
  EXPECT_DOUBLE_EQ(heavy.p_ls_pa, 60e5);
  EXPECT_GT(light.q_a_m3_s, 0.0);  // extend feeds chamber A
  EXPECT_LT(light.q_b_m3_s, 0.0);  // and drains B
}

TEST(EhpvTest, MeteredFlowIsLimitedByThePumpFlow) {
  Ehpv v{EhpvParams{}};
  v.set_spool(-1.0);
  Oil oil{OilParams{}};
  const auto f = v.Flows(oil, LpmToM3s(5.0), 2e5, 5e5, 0.0, 1e5, 140e5);
  EXPECT_NEAR(f.q_pump_used_m3_s, LpmToM3s(5.0), kAllPumpFlowTolM3s);
  EXPECT_GT(f.q_b_m3_s, 0.0);  // retract feeds chamber B
}

// Near the relief the margin is no longer available: an uncompensated section then meters
// less under load (the load-dependent flow of docs/system.md 4), a compensated one the same.
TEST(EhpvTest, UncompensatedFlowFallsWhenTheLoadLeavesNoMarginBelowTheRelief) {
  Oil oil{OilParams{}};
  Ehpv v{EhpvParams{}};
  v.set_spool(0.6);
  const auto light = v.Flows(oil, LpmToM3s(19.3), 20e5, 2e5, 0.0, 1e5, 140e5);
  const auto heavy = v.Flows(oil, LpmToM3s(19.3), 137e5, 2e5, 0.0, 1e5, 140e5);
  EXPECT_LT(heavy.q_pump_used_m3_s, 0.7 * light.q_pump_used_m3_s);
  EXPECT_NEAR(heavy.supply_pressure_pa, 140e5, kSupplyPressureTolPa);
}

TEST(EhpvTest, CompensatedSectionMetersAtItsOwnDrop) {
  Oil oil{OilParams{}};
  EhpvParams p;
  Ehpv unc{p};
  p.compensated = true;
  Ehpv comp{p};
  unc.set_spool(0.6);
  comp.set_spool(0.6);
  const auto fu = unc.Flows(oil, LpmToM3s(19.3), 20e5, 2e5, 0.0, 1e5, 140e5);
  const auto fc = comp.Flows(oil, LpmToM3s(19.3), 20e5, 2e5, 0.0, 1e5, 140e5);
  const double margin = fu.supply_pressure_pa - fu.p_ls_pa;
  EXPECT_NEAR(fc.q_pump_used_m3_s / fu.q_pump_used_m3_s, std::sqrt(p.compensator_dp_pa / margin), kCompensatorRatioTol);
}

TEST(EhpvTest, BlockReturnsTheSpoolToNeutral) {
  Ehpv v{EhpvParams{}};
  v.set_spool(0.8);
  TimeNs now = 0;
  for (int i = 0; i < 5000; ++i, now += kDtNs) v.Step(0.8, true, now, kDt);
  EXPECT_EQ(v.spool(), 0.0);
}

TEST(EhpvTest, NonFiniteCommandIsTreatedAsNeutral) {
  Ehpv v{EhpvParams{}};
  TimeNs now = 0;
  for (int i = 0; i < 5000; ++i, now += kDtNs) v.Step(std::nan(""), false, now, kDt);
  EXPECT_EQ(v.spool(), 0.0);
}

TEST(EhpvTest, RejectsAMeteringTableThatIsNotIncreasing) {
  EhpvParams p;
  p.metering_area_mm2 = Table1D{{0.2, 0.1}, {0.0, 1.0}};
  EXPECT_THROW(Ehpv{p}, ConfigError);
}

}  // namespace
}  // namespace ehsteer::plant
