#include "plant/cylinder.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"

namespace ehsteer::plant {
namespace {

constexpr double kDt = 1e-4;
constexpr double kBeta = 5e8;
constexpr double kRelief = 140e5;

TEST(CylinderTest, AnnulusAreaMatchesTable1) {
  EXPECT_NEAR(CylinderParams{}.AnnulusArea() * 1e4, 18.65, 0.01);  // cm^2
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
  EXPECT_NEAR(c.state().p_a_pa, expected, 0.01 * expected);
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
  CylinderInputs in;
  in.q_a_m3_s = 1e-4;
  in.q_b_m3_s = -1e-4;
  for (int i = 0; i < 3000; ++i) c.Step(in, 1.0, kDt);
  EXPECT_NEAR(c.state().velocity_m_s, 1e-4 / c.area(), 0.02 * 1e-4 / c.area());
}

TEST(CylinderTest, FrictionFollowsTheStribeckCurve) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  // Sliding slowly: friction close to static; fast: Coulomb plus viscous.
  c.mutable_state().velocity_m_s = 1e-5;
  c.Step(CylinderInputs{}, 1.0, kDt);
  EXPECT_NEAR(c.state().friction_force_n, p.static_friction_n, 5.0);
  Cylinder d(p, kBeta, kRelief);
  d.mutable_state().velocity_m_s = 0.05;
  d.Step(CylinderInputs{}, 1.0, kDt);
  const double v = d.state().velocity_m_s;  // after the (implicit) step
  EXPECT_NEAR(d.state().friction_force_n, p.coulomb_friction_n + p.viscous_n_s_m * v, 1.0);
}

TEST(CylinderTest, EndStopHoldsThePistonInsideTheStroke) {
  CylinderParams p;
  Cylinder c(p, kBeta, kRelief);
  CylinderInputs in;
  in.q_a_m3_s = 2e-4;
  in.q_b_m3_s = -2e-4;
  for (int i = 0; i < 20000; ++i) c.Step(in, 1.0, kDt);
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
  EXPECT_NEAR(c.state().load_force_n, 1e6 * v * v, 0.05 * 1e6 * v * v);
}

TEST(CylinderTest, RejectsRodWiderThanPiston) {
  CylinderParams p;
  p.rod_diameter_m = 0.07;
  EXPECT_THROW(Cylinder(p, kBeta, kRelief), ConfigError);
}

}  // namespace
}  // namespace ehsteer::plant
