#include "plant/cylinder.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"

namespace ehsteer::plant {
namespace {

/// Table 1 gives the annulus area to 0.01 cm^2
constexpr double kTable1AreaTolCm2 = 0.01;
/// The pressure of a compressed chamber against beta / V * dV: 1 % (V changes a little while it fills)
constexpr double kCompressionRelTol = 0.01;
/// Steady velocity against flow / area after 0.3 s: 2 % (the approach is not over to the last bit)
constexpr double kSteadyVelocityRelTol = 0.02;
/// Friction at 1e-5 m/s against the static friction: the Stribeck curve has not dropped by more
constexpr double kStribeckSlowTolN = 5.0;
/// Friction at 0.05 m/s against Coulomb plus viscous: the Stribeck term has decayed to below 1 N
constexpr double kStribeckFastTolN = 1.0;
/// The quadratic load against k v^2 while the velocity still settles: 5 %
constexpr double kQuadraticLoadRelTol = 0.05;

constexpr double kDt = 1e-4;
constexpr double kBeta = 5e8;
constexpr double kRelief = 140e5;

// A balanced flow `q_m3_s` into chamber A and out of B for `steps` steps (the valve open).
void PushFlow(Cylinder& c, double q_m3_s, int steps) {
  CylinderInputs in;
  in.q_a_m3_s = q_m3_s;
  in.q_b_m3_s = -q_m3_s;
  for (int i = 0; i < steps; ++i) c.Step(in, 1.0, kDt);
}

TEST(CylinderTest, AnnulusAreaMatchesTable1) {
  EXPECT_NEAR(CylinderParams{}.AnnulusArea() * 1e4, 18.65, kTable1AreaTolCm2);  // cm^2
}

TEST(CylinderTest, PressureRisesWithCompressibilityWhileStuck) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  CylinderInputs in;
  in.q_a_m3_s = 1e-6;  // 1 cm^3/s into A
  for (int i = 0; i < 100; ++i) c.Step(in, 1.0, kDt);  // 10 ms
  const double v_a = p.dead_volume_m3 + c.area() * 0.5 * p.stroke_m;
  const double expected = kBeta / v_a * 1e-6 * 0.01;
  EXPECT_TRUE(c.state().stuck);
  EXPECT_NEAR(c.state().p_a_pa, expected, kCompressionRelTol * expected);
}

// F_C = F_pr + f_p (p_A + p_B) (docs/datasheets.md 6): the same pressure difference that breaks the
// piston away with empty chambers leaves it stuck when both chambers are pressurised.
TEST(CylinderTest, SealFrictionGrowsWithChamberPressure) {
  CylinderParams p;
  p.pressure_friction_n_per_pa = 1e-5;  // 100 N per 100 bar of p_A + p_B
  const double dp = (p.static_friction_n + 75.0) / CylinderParams{}.AnnulusArea();
  Cylinder empty(p, kBeta, kRelief);
  empty.mutable_state().p_a_pa = dp;
  empty.Step(CylinderInputs{}, 1.0, kDt);
  EXPECT_FALSE(empty.state().stuck);
  Cylinder pressed(p, kBeta, kRelief);
  pressed.mutable_state().p_a_pa = 50e5 + dp;  // + (600/400) x 1e-5 x ~100 bar = +150 N break-away
  pressed.mutable_state().p_b_pa = 50e5;
  pressed.Step(CylinderInputs{}, 1.0, kDt);
  EXPECT_TRUE(pressed.state().stuck);
}

// Compressibility at a reversal: the fed chamber must be compressed up to the break-away
// pressure before the piston moves, t = V dp / (beta q), so a heavier load waits longer.
TEST(CylinderTest, ALoadedPistonWaitsForItsChamberToCompress) {
  CylinderParams p;
  p.pressure_friction_n_per_pa = 0.0;
  p.internal_leakage_m3_s_pa = 0.0;  // (it would bleed 1.5 % of the flow at 30 bar)
  auto first_motion_s = [&](double extra_static_n) {
    Cylinder c(p, kBeta, kRelief);
    CylinderInputs in;
    in.q_a_m3_s = 2e-5;  // 1.2 L/min
    in.extra_static_n = extra_static_n;
    in.extra_coulomb_n = extra_static_n;
    for (int i = 1; i < 100000; ++i) {
      c.Step(in, 1.0, kDt);
      if (c.state().velocity_m_s > 0.0) return i * kDt;
    }
    return -1.0;
  };
  const double v_a = p.dead_volume_m3 + CylinderParams{}.AnnulusArea() * 0.5 * p.stroke_m;
  for (const double load : {0.0, 2000.0, 5000.0}) {
    const double dp = (p.static_friction_n + load) / CylinderParams{}.AnnulusArea();
    EXPECT_NEAR(first_motion_s(load), v_a * dp / (kBeta * 2e-5), 2 * kDt) << load;
  }
  EXPECT_GT(first_motion_s(5000.0), 5.0 * first_motion_s(0.0));
}

TEST(CylinderTest, StaysStuckBelowStaticFrictionAndBreaksAwayAbove) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  c.mutable_state().p_a_pa = 0.9 * p.static_friction_n / c.area();
  c.Step(CylinderInputs{}, 1.0, kDt);
  EXPECT_TRUE(c.state().stuck);
  EXPECT_EQ(c.state().velocity_m_s, 0.0);
  c.mutable_state().p_a_pa = 1.2 * p.static_friction_n / c.area();
  c.Step(CylinderInputs{}, 1.0, kDt);
  EXPECT_FALSE(c.state().stuck);
  EXPECT_GT(c.state().velocity_m_s, 0.0);
}

TEST(CylinderTest, SteadyVelocityIsFlowOverArea) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  PushFlow(c, 1e-4, 3000);
  EXPECT_NEAR(c.state().velocity_m_s, 1e-4 / c.area(), kSteadyVelocityRelTol * 1e-4 / c.area());
}

TEST(CylinderTest, FrictionFollowsTheStribeckCurve) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  // Sliding slowly: friction close to static; fast: Coulomb plus viscous.
  c.mutable_state().velocity_m_s = 1e-5;
  c.Step(CylinderInputs{}, 1.0, kDt);
  EXPECT_NEAR(c.state().friction_force_n, p.static_friction_n, kStribeckSlowTolN);
  Cylinder d(p, kBeta, kRelief);
  d.mutable_state().velocity_m_s = 0.05;
  d.Step(CylinderInputs{}, 1.0, kDt);
  const double v = d.state().velocity_m_s;  // after the (implicit) step
  EXPECT_NEAR(d.state().friction_force_n, p.coulomb_friction_n + p.viscous_n_s_m * v, kStribeckFastTolN);
}

TEST(CylinderTest, EndStopHoldsThePistonInsideTheStroke) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  PushFlow(c, 2e-4, 20000);
  // At rest against the stop its spring carries at most the relief force: the penetration is at
  // most relief force / stiffness (1.3 mm), plus 1 um for the integration. (The bound had been
  // doubled "for the approach", but after 20000 steps the approach is long over.)
  const double relief_force = kRelief * c.area();
  EXPECT_LT(c.state().position_m, 0.5 * p.stroke_m + relief_force / p.end_stop_stiffness_n_m + 1e-6);
  EXPECT_LE(c.state().p_a_pa, kRelief);
}

TEST(CylinderTest, QuadraticLoadOpposesMotion) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  CylinderInputs in;
  in.q_a_m3_s = 1e-4;
  in.q_b_m3_s = -1e-4;
  in.load_quadratic_n_s2_m2 = 1e6;
  for (int i = 0; i < 3000; ++i) c.Step(in, 1.0, kDt);
  const double v = c.state().velocity_m_s;
  EXPECT_NEAR(c.state().load_force_n, 1e6 * v * v, kQuadraticLoadRelTol * 1e6 * v * v);
}

TEST(CylinderTest, RejectsRodWiderThanPiston) {
  CylinderParams p;
  p.rod_diameter_m = 0.07;
  EXPECT_THROW(Cylinder(p, kBeta, kRelief), ConfigError);
}

}  // namespace
}  // namespace ehsteer::plant
