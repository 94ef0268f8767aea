// Two geometric path-tracking laws, for comparison with the chained-form law.
//
// Pure pursuit (Coulter 1992), rear-axle reference: steer onto the circle through the rear-axle
// centre and a goal point on the path a lookahead distance ahead (the caller picks the goal,
// e.g. Path::At(s + lookahead_m)):
//   alpha = atan2(gy - y, gx - x) - yaw,   l = |goal - rear axle|,
//   delta = arctan( 2 L sin(alpha) / l )
// Stanley (Hoffmann, Thrun et al. 2007), front-axle reference:
//   delta = -th - arctan( k e / (v_soft + |v|) )
//   (e lateral deviation of the front-axle centre, + left; th heading error, vehicle - path)
// Outputs are clamped to +-max_steer_rad. Step is pure: no allocation, no I/O, no clock;
// non-finite inputs give 0 and a fault status.
#pragma once

#include "guidance/chained_form.h"

namespace ehsteer::guidance {

struct PurePursuitParams {
  double wheelbase_m = 2.2;
  double lookahead_m = 4.0;
  double max_steer_rad = 0.61;

  void Validate() const;
};

struct PurePursuitInputs {
  double x_m = 0.0;  ///< rear-axle centre
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double goal_x_m = 0.0;
  double goal_y_m = 0.0;
};

class PurePursuitTracker {
 public:
  explicit PurePursuitTracker(const PurePursuitParams& params);
  TrackerOutputs Step(const PurePursuitInputs& in) const;
  const PurePursuitParams& params() const { return params_; }

 private:
  PurePursuitParams params_;
};

struct StanleyParams {
  double gain_per_s = 1.0;       ///< k
  double softening_m_s = 0.5;    ///< keeps the law finite at standstill
  double max_steer_rad = 0.61;

  void Validate() const;
};

struct StanleyInputs {
  double front_lateral_m = 0.0;
  double heading_error_rad = 0.0;
  double speed_m_s = 0.0;
};

class StanleyTracker {
 public:
  explicit StanleyTracker(const StanleyParams& params);
  TrackerOutputs Step(const StanleyInputs& in) const;
  const StanleyParams& params() const { return params_; }

 private:
  StanleyParams params_;
};

}  // namespace ehsteer::guidance
