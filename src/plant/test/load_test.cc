#include "plant/load.h"

#include <cmath>

#include <gtest/gtest.h>

#include "common/error.h"

namespace ehsteer::plant {
namespace {

/// The load coefficient against the orifice law written out: rounding only
constexpr double kLoadLawRelTol = 1e-9;
/// The orifice sized for a peak load gives that load back: the inverse is solved, not exact
constexpr double kOrificeInverseRelTol = 1e-6;

constexpr double kRho = 870.0;

TEST(HilLoadTest, LoadGrowsWithSpeedSquaredPerTheOrificeEquation) {
  HilLoadParams p;
  const double apv = 2e-6;
  const double k = HilLoadCoefficient(p, kRho, apv);
  const double ap = p.PistonArea();
  const double ydot = 0.02;
  const double fp = kRho * ap * ap * ap / (2 * p.discharge_coefficient * p.discharge_coefficient) *
                    (ydot / apv) * (ydot / apv);
  EXPECT_NEAR(k * ydot * ydot, fp, kLoadLawRelTol * fp);
}

TEST(HilLoadTest, OrificeForAPeakLoadGivesThatLoadAtThePeakSpeed) {
  HilLoadParams p;
  for (double peak : {1200.0, 2300.0}) {
    const double apv = HilOrificeForPeakLoad(p, kRho, peak, 0.017);
    EXPECT_NEAR(HilLoadCoefficient(p, kRho, apv) * 0.017 * 0.017, peak, kOrificeInverseRelTol * peak);
  }
}

TEST(HilLoadTest, AWideOpenOrificeGivesNoLoad) {
  EXPECT_EQ(HilLoadCoefficient(HilLoadParams{}, kRho, 0.0), 0.0);
}

TEST(HilLoadTest, RejectsANonPositivePeakLoad) {
  EXPECT_THROW(HilOrificeForPeakLoad(HilLoadParams{}, kRho, -5.0, 0.01), ConfigError);
}

}  // namespace
}  // namespace ehsteer::plant
