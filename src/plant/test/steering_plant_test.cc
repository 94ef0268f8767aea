// Unit tests of the composed steering plant (steering_plant.h, docs/plant.md "Steering plant"):
// what the plant promises as a whole, on the default parameters, at 0.2 ms (the old default step;
// the simulation now runs 0.5 ms, test/integration_study_test.cc compares the steps).
#include "plant/steering_plant.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "common/time.h"
#include "common/units.h"

namespace ehsteer::plant {
namespace {

/// The 30 deg end stop of the thesis's geometry, given to 0.01 deg
constexpr double kStopAngleTolDeg = 0.01;

constexpr double kDtS = 2.0e-4;  // 0.2 ms, the counts of steps below assume it
constexpr TimeNs kDtNs = 200'000;

// Runs the plant for `seconds` from `*now`, advancing it; returns the last outputs.
const SteeringPlantOutputs& RunFor(SteeringPlant& plant, const SteeringPlantInputs& in,
                                   double seconds, TimeNs* now) {
  const long steps = std::lround(seconds / kDtS);
  for (long k = 0; k < steps; ++k) {
    plant.Step(in, *now, kDtS);
    *now += kDtNs;
  }
  return plant.outputs();
}

SteeringPlantInputs OpenEhpv(double command) {
  SteeringPlantInputs in;
  in.automatic_mode = true;
  in.ehpv_block = false;
  in.ehpv_command = command;
  return in;
}

// Mean steering rate [deg/s] over `window_s` after `settle_s`, starting from the centre.
double SteeringRateDegS(const SteeringPlantInputs& in, double settle_s, double window_s) {
  SteeringPlant plant{SteeringPlantParams{}};
  TimeNs now = 0;
  RunFor(plant, in, settle_s, &now);
  const double a0 = plant.outputs().angle_deg;
  RunFor(plant, in, window_s, &now);
  return (plant.outputs().angle_deg - a0) / window_s;
}

// A blocked EHPV with no EPS torque holds the wheel: the cylinder sticks (Karnopp) and no port
// opens, so the angle may change only by the settling of the chamber pressures from 0 -- far less
// than one ADC step of the sensor (0.034 deg).
constexpr double kHoldDriftDeg = 1e-3;

TEST(SteeringPlantTest, AtRestWithTheValveBlockedNothingMoves) {
  SteeringPlant plant{SteeringPlantParams{}};
  plant.SetAngle(10.0);
  SteeringPlantInputs in;  // blocked, automatic, no torque
  TimeNs now = 0;
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 25'000; ++k) {  // 5 s
    plant.Step(in, now, kDtS);
    now += kDtNs;
    lo = std::min(lo, plant.outputs().angle_deg);
    hi = std::max(hi, plant.outputs().angle_deg);
  }
  EXPECT_NEAR(lo, 10.0, kHoldDriftDeg);
  EXPECT_NEAR(hi, 10.0, kHoldDriftDeg);
  EXPECT_EQ(plant.outputs().ehpv_flow_lpm, 0.0);
}

// The spool must have left its overlap and the cylinder broken away: 0.3 s at half command moves
// the wheel several degrees; 1 deg is well clear of any pressure settling and of the sensor step.
constexpr double kMinTravelDeg = 1.0;

TEST(SteeringPlantTest, PositiveCommandSteersLeftNegativeSteersRight) {
  for (const double u : {0.5, -0.5}) {
    SteeringPlant plant{SteeringPlantParams{}};
    TimeNs now = 0;
    const SteeringPlantOutputs& out = RunFor(plant, OpenEhpv(u), 0.3, &now);
    // + = extend = chamber A fed = steer left (+ angle): ehpv.h, cylinder.h, geometry.h.
    EXPECT_GT(u * out.angle_deg, kMinTravelDeg) << "command " << u << " angle " << out.angle_deg;
    EXPECT_GT(u * out.stroke_m, 0.0);
    EXPECT_GT(u * out.spool, 0.0);
  }
}

// A larger set-point opens the spool further: the rate must grow by a clear margin, not by noise
// of the integration (the rate changes by tens of percent between these commands).
constexpr double kRateGrowthFactor = 1.1;

TEST(SteeringPlantTest, SteeringRateGrowsWithTheSetPoint) {
  double previous = 0.0;
  for (const double u : {0.3, 0.5, 0.8}) {
    const double rate = SteeringRateDegS(OpenEhpv(u), 0.3, 0.3);
    EXPECT_GT(rate, kRateGrowthFactor * previous) << "command " << u;
    previous = rate;
  }
}

// The end stops are a stiff spring-damper at +-L/2 (+-30 deg): at rest the rod presses into the
// spring until it carries at most the relief pressure on the piston, x = p_relief A / k_stop
// (1.33 mm, 0.71 deg with the defaults). The bound allows that plus 5 % for the pressure settling.
constexpr double kStopPenetrationMargin = 1.05;
// Pushing on: the rod must not creep further; 0.01 deg is a third of an ADC step.
constexpr double kStopCreepDeg = 0.01;

TEST(SteeringPlantTest, StopsAtTheEndStopsAndStaysThere) {
  for (const double u : {1.0, -1.0}) {
    SteeringPlantParams p;
    SteeringPlant plant{p};
    const double half_stroke_m = 0.5 * p.cylinder.stroke_m;
    const double stop_deg = StrokeToAngleDeg(p.geometry, half_stroke_m);
    const double max_over_m = p.pump.relief_pressure_pa * plant.cylinder().area() /
                              p.cylinder.end_stop_stiffness_n_m;
    const double max_deg =
        StrokeToAngleDeg(p.geometry, half_stroke_m + kStopPenetrationMargin * max_over_m);
    ASSERT_NEAR(stop_deg, 30.0, kStopAngleTolDeg);
    TimeNs now = 0;
    RunFor(plant, OpenEhpv(u), 4.0, &now);  // 60 deg of travel at >= 45 deg/s: under 1.5 s
    const double at_stop = plant.outputs().angle_deg;
    EXPECT_GE(u * at_stop, stop_deg) << "command " << u;
    EXPECT_LE(u * at_stop, max_deg) << "command " << u;
    RunFor(plant, OpenEhpv(u), 2.0, &now);  // keep pushing
    EXPECT_NEAR(plant.outputs().angle_deg, at_stop, kStopCreepDeg);
    EXPECT_LT(std::abs(plant.outputs().velocity_m_s), 1e-4);
  }
}

// The EPS path: in manual mode (system = "eps") the EHPV is forced to neutral and the motor turns
// the column, which opens the hydrostatic valve. 0.5 N m (continuous rating ~0.52) for 0.5 s.
constexpr double kEpsTorqueNm = 0.5;

TEST(SteeringPlantTest, EpsTorqueTurnsTheWheelBothWays) {
  double angles[2];
  int i = 0;
  for (const double t : {kEpsTorqueNm, -kEpsTorqueNm}) {
    SteeringPlant plant{SteeringPlantParams{}};
    SteeringPlantInputs in;
    in.automatic_mode = false;
    in.eps_torque_nm = t;
    TimeNs now = 0;
    angles[i++] = RunFor(plant, in, 0.5, &now).angle_deg;
  }
  EXPECT_GT(std::abs(angles[0]), kMinTravelDeg);
  EXPECT_GT(std::abs(angles[1]), kMinTravelDeg);
  EXPECT_LT(angles[0] * angles[1], 0.0) << angles[0] << " " << angles[1];
}

// docs/plant.md: the hydrostatic valve is never bypassed; in automatic mode with the EHPV blocked
// the PVP's surplus (all of Q_P) reaches it and the EPS motor still steers.
TEST(SteeringPlantTest, EpsSteersInAutomaticModeWithTheEhpvBlocked) {
  SteeringPlant plant{SteeringPlantParams{}};
  SteeringPlantInputs in;  // automatic, EHPV blocked
  in.eps_torque_nm = kEpsTorqueNm;
  TimeNs now = 0;
  const SteeringPlantOutputs& out = RunFor(plant, in, 0.5, &now);
  EXPECT_EQ(out.ehpv_flow_lpm, 0.0);
  EXPECT_GT(std::abs(out.angle_deg), kMinTravelDeg);
  EXPECT_NE(out.hydrostatic_flow_lpm, 0.0);
}

TEST(SteeringPlantTest, ManualModeIgnoresTheEhpvCommand) {
  SteeringPlant plant{SteeringPlantParams{}};
  SteeringPlantInputs in = OpenEhpv(1.0);
  in.automatic_mode = false;  // the directional valve de-energised: EHPV forced to neutral
  TimeNs now = 0;
  const SteeringPlantOutputs& out = RunFor(plant, in, 1.0, &now);
  EXPECT_EQ(out.spool, 0.0);
  EXPECT_EQ(out.ehpv_flow_lpm, 0.0);
  EXPECT_NEAR(out.angle_deg, 0.0, kHoldDriftDeg);
}

// The HIL load cylinder's orifice force k v|v| opposes motion: a heavy coefficient must slow the
// wheel by a clear margin: at least 10 % (it is about 17 % at command 0.8 with the defaults).
constexpr double kHeavyLoadNs2m2 = 2.0e6;  // ~1 kN at 22 mm/s, a loaded rig test
constexpr double kLoadSlowdownFactor = 0.9;

TEST(SteeringPlantTest, HilLoadSlowsTheMotion) {
  const double free_rate = SteeringRateDegS(OpenEhpv(0.8), 0.3, 0.3);
  SteeringPlantInputs loaded = OpenEhpv(0.8);
  loaded.load_quadratic_n_s2_m2 = kHeavyLoadNs2m2;
  const double loaded_rate = SteeringRateDegS(loaded, 0.3, 0.3);
  EXPECT_GT(loaded_rate, 0.0);
  EXPECT_LT(loaded_rate, kLoadSlowdownFactor * free_rate) << free_rate << " " << loaded_rate;
}

// The sensor: without noise, each sample is the true angle quantised to the ADC step (0.3 m /
// 4095 = 73 um of stroke, ~0.034 deg at the centre, more towards the stops). The error bound is
// half an ADC step at the worst slope over the travel (1 / cos 30 deg) plus 1e-9 of rounding.
double AdcStepDeg() {
  const WheelAngleSensorParams s;
  const SteeringGeometryParams g;
  const double q_m = s.span_m / (std::ldexp(1.0, s.adc_bits) - 1.0);
  return q_m * AngleRateDegPerM(g, 0.0) / std::cos(30.0 * kPi / 180.0);
}

TEST(SteeringPlantTest, SensorIsQuantisedAndFollowsTheTrueAngle) {
  SteeringPlantParams p;
  p.sensor.noise_std_deg = 0.0;
  SteeringPlant plant{p};
  const double half_step_deg = 0.5 * AdcStepDeg() + 1e-9;
  TimeNs now = 0;
  int samples = 0;
  double max_err = 0.0, max_angle = 0.0;
  for (int k = 0; k < 10'000; ++k) {  // 2 s steering left
    const SteeringPlantOutputs& out = plant.Step(OpenEhpv(0.5), now, kDtS);
    now += kDtNs;
    if (!out.new_sample) continue;
    ++samples;
    max_err = std::max(max_err, std::abs(out.measured_angle_deg - out.angle_deg));
    max_angle = std::max(max_angle, out.angle_deg);
  }
  EXPECT_EQ(samples, 200);  // 10 ms sample period over 2 s
  EXPECT_GT(max_angle, 5.0);
  EXPECT_LE(max_err, half_step_deg);
  EXPECT_GT(max_err, 0.0);  // quantised: not the exact true angle
}

// With noise, at rest: the readings scatter about the quantised true angle with the configured
// standard deviation. Over 1000 samples the sample standard deviation is within ~2.2 % (1 sigma)
// of the true one, so 20 % is a loose bound; the mean is within the half ADC step plus 4 standard
// errors (4 * 0.05 / sqrt(1000)).
constexpr double kNoiseStdDeg = 0.05;
constexpr double kNoiseStdRelTol = 0.2;

TEST(SteeringPlantTest, SensorNoiseIsAsConfigured) {
  SteeringPlantParams p;
  p.sensor.noise_std_deg = kNoiseStdDeg;
  SteeringPlant plant{p};
  plant.SetAngle(5.0);
  TimeNs now = 0;
  SteeringPlantInputs in;
  double sum = 0.0, sum2 = 0.0, true_angle = 0.0;
  int n = 0;
  for (int k = 0; k < 50'000; ++k) {  // 10 s, 1000 samples
    const SteeringPlantOutputs& out = plant.Step(in, now, kDtS);
    now += kDtNs;
    if (!out.new_sample) continue;
    const double e = out.measured_angle_deg - out.angle_deg;
    sum += e;
    sum2 += e * e;
    true_angle = out.angle_deg;
    ++n;
  }
  ASSERT_EQ(n, 1000);
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(true_angle, 5.0, kHoldDriftDeg);
  EXPECT_NEAR(mean, 0.0, 0.5 * AdcStepDeg() + 4.0 * kNoiseStdDeg / std::sqrt(n));
  EXPECT_NEAR(sd, kNoiseStdDeg, kNoiseStdRelTol * kNoiseStdDeg);
}

// Flow accounting the plant exposes: the EHPV meters in at most what the pump delivers (the rest
// passes on to the hydrostatic valve, Q_bp = Q_P - Q_in >= 0), and the delivered flow is the
// commanded 19.3 L/min less the gear pump's leakage (a few percent at these pressures).
constexpr double kFlowRoundingLpm = 1e-9;
constexpr double kPumpLeakageFraction = 0.1;

TEST(SteeringPlantTest, EhpvMetersInNoMoreThanThePumpDelivers) {
  SteeringPlant plant{SteeringPlantParams{}};
  TimeNs now = 0;
  double max_in = 0.0;
  for (int k = 0; k < 10'000; ++k) {
    const SteeringPlantOutputs& out = plant.Step(OpenEhpv(1.0), now, kDtS);
    now += kDtNs;
    EXPECT_GE(out.ehpv_flow_lpm, -kFlowRoundingLpm);
    EXPECT_LE(out.ehpv_flow_lpm, out.pump_flow_lpm + kFlowRoundingLpm);
    EXPECT_LE(out.pump_flow_lpm, 19.3 + kFlowRoundingLpm);
    EXPECT_GE(out.pump_flow_lpm, (1.0 - kPumpLeakageFraction) * 19.3);
    max_in = std::max(max_in, out.ehpv_flow_lpm);
  }
  EXPECT_GT(max_in, 1.0);  // the valve did open
}

// Non-finite pump flow is taken as 0 (docs/plant.md: "0 if not finite"): no flow, no NaN state.
TEST(SteeringPlantTest, NonFinitePumpFlowGivesNoFlowAndFiniteState) {
  for (const double q : {std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity()}) {
    SteeringPlant plant{SteeringPlantParams{}};
    SteeringPlantInputs in = OpenEhpv(1.0);
    in.pump_flow_lpm = q;
    TimeNs now = 0;
    const SteeringPlantOutputs& out = RunFor(plant, in, 0.5, &now);
    EXPECT_TRUE(std::isfinite(out.angle_deg));
    EXPECT_TRUE(std::isfinite(out.p_a_pa));
    EXPECT_TRUE(std::isfinite(out.p_pump_pa));
    EXPECT_EQ(out.pump_flow_lpm, 0.0);
    EXPECT_NEAR(out.angle_deg, 0.0, kHoldDriftDeg);
  }
}

}  // namespace
}  // namespace ehsteer::plant
