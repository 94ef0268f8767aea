// Stroke-to-steered-angle curve of the test tractor (docs/system.md 2: given in the thesis only as a
// plot; this is the project's documented choice, see docs/plant.md).
//
//   delta = asin(x / R_arm)       x: cylinder stroke from centre [m], delta + = left
// R_arm is the effective steering-arm lever. The default 0.123 m gives +-30 deg at the end stops
// (+-61.5 mm) and 2.15 mm of stroke per degree at the centre.
#pragma once

namespace ehsteer::plant {

struct SteeringGeometryParams {
  double arm_length_m = 0.123;
  void Validate(double half_stroke_m) const;
};

double StrokeToAngleDeg(const SteeringGeometryParams& g, double stroke_m);
double AngleToStrokeM(const SteeringGeometryParams& g, double angle_deg);
/// d(angle)/d(stroke) at a stroke [deg/m].
double AngleRateDegPerM(const SteeringGeometryParams& g, double stroke_m);

}  // namespace ehsteer::plant
