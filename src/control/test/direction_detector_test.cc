#include "control/direction_detector.h"

#include <gtest/gtest.h>

namespace ehsteer::control {
namespace {

/// The noise estimate after 2000 steps of a steady alternation: its filter has settled
constexpr double kSettledNoiseTolDeg = 1e-6;
/// The band, a multiple of the settled noise estimate
constexpr double kSettledBandTolDeg = 1e-5;

constexpr double kDt = 0.01;

TEST(DirectionDetectorTest, BandIsTheNoiseTimesItsFactorOrTheMinimum) {
  DirectionDetectorParams p;
  DirectionDetector d(p);
  EXPECT_DOUBLE_EQ(d.band_deg(), p.min_band_deg);
  // A target alternating +-0.1: every second difference is 0.4 -> sigma -> 0.4.
  for (int k = 0; k < 2000; ++k) d.Update(k % 2 ? 0.1 : -0.1, kDt);
  EXPECT_NEAR(d.noise_deg(), 0.4, kSettledNoiseTolDeg);
  EXPECT_NEAR(d.band_deg(), 4.0 * 0.4, kSettledBandTolDeg);
  int changes = 0;  // once the band has grown, +-0.1 never flips it
  for (int k = 0; k < 1000; ++k) changes += (d.Update(k % 2 ? 0.1 : -0.1, kDt), d.changed());
  EXPECT_EQ(changes, 0);
}

TEST(DirectionDetectorTest, ChangesOnlyWhenTheTargetRetreatsFromItsExtremeByTheBand) {
  DirectionDetectorParams p;
  p.noise_factor = 0.0;
  p.min_band_deg = 1.0;
  DirectionDetector d(p);
  EXPECT_EQ(d.Update(0.0, kDt), 0);
  EXPECT_EQ(d.Update(0.5, kDt), 0);
  EXPECT_EQ(d.Update(1.5, kDt), 1);
  EXPECT_TRUE(d.changed());
  EXPECT_EQ(d.Update(3.0, kDt), 1);   // new extreme 3.0
  EXPECT_EQ(d.Update(2.1, kDt), 1);   // back by 0.9: inside the band
  EXPECT_FALSE(d.changed());
  EXPECT_EQ(d.Update(1.9, kDt), -1);  // back by 1.1
  EXPECT_TRUE(d.changed());
}

TEST(DirectionDetectorTest, RejectsBadParametersNamingTheKey) {
  DirectionDetectorParams p;
  p.noise_time_s = 0.0;
  try {
    p.Validate("controller.direction");
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("controller.direction_noise_time_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace ehsteer::control
