#include "plant/oil.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/test/tolerances.h"

namespace ehsteer::plant {
namespace {

/// The orifice flow just below and at the laminar transition: continuous to 1e-12 m^3/s
constexpr double kContinuityTolM3s = 1e-12;

TEST(OilTest, ViscosityFallsExponentiallyWithTemperature) {
  OilParams p;
  Oil oil(p);
  oil.SetTemperature(p.temperature_ref_c + 10.0);
  EXPECT_NEAR(oil.viscosity(), p.viscosity_ref_pa_s * std::exp(-p.viscosity_temp_coeff_per_k * 10.0), test::kClosedFormTol);
  EXPECT_GT(oil.fluidity_ratio(), 1.0);
}

TEST(OilTest, DischargeCoefficientFollowsTheReynoldsLaw) {
  OilParams p;
  Oil oil(p);
  const double dp = 10e5, dh = 1e-3;
  const double v = std::sqrt(2.0 * dp / p.density_kg_m3);
  const double re = p.density_kg_m3 * v * dh / p.viscosity_ref_pa_s;
  EXPECT_NEAR(oil.DischargeCoefficient(dh, dp), 1.0 / std::sqrt(p.cd_k1 / re + p.cd_k2), test::kClosedFormTol);
}

TEST(OilTest, ColdOilHasALowerDischargeCoefficient) {
  Oil warm{OilParams{}};
  Oil cold{OilParams{}};
  cold.SetTemperature(0.0);
  EXPECT_LT(cold.DischargeCoefficient(1e-3, 10e5), warm.DischargeCoefficient(1e-3, 10e5));
}

TEST(OilTest, OrificeFlowIsTurbulentAboveAndLinearBelowTheTransition) {
  OilParams p;
  Oil oil(p);
  const double cd = 0.7, a = 1e-6;
  EXPECT_NEAR(oil.OrificeFlow(cd, a, 4e5), cd * a * std::sqrt(2.0 * 4e5 / p.density_kg_m3), test::kClosedFormTol);
  EXPECT_NEAR(oil.OrificeFlow(cd, a, -4e5), -oil.OrificeFlow(cd, a, 4e5), test::kClosedFormTol);
  // Continuous at the transition, linear below it.
  const double at = oil.OrificeFlow(cd, a, p.dp_laminar_pa);
  EXPECT_NEAR(oil.OrificeFlow(cd, a, p.dp_laminar_pa * (1 - 1e-9)), at, kContinuityTolM3s);
  EXPECT_NEAR(oil.OrificeFlow(cd, a, 0.5 * p.dp_laminar_pa), 0.5 * at, test::kClosedFormTol);
  EXPECT_EQ(oil.OrificeFlow(cd, 0.0, 1e6), 0.0);
}

TEST(OilTest, RejectsNonPositiveDensityNamingTheField) {
  OilParams p;
  p.density_kg_m3 = -1.0;
  try {
    Oil oil(p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("oil.density_kg_m3 = -1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ehsteer::plant
