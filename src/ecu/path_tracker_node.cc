#include "ecu/path_tracker_node.h"

#include <cmath>

#include "can/j1939.h"
#include "can/messages.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::ecu {

const char* ToString(TrackingLaw law) {
  switch (law) {
    case TrackingLaw::kChainedForm: return "chained_form";
    case TrackingLaw::kPurePursuit: return "pure_pursuit";
    case TrackingLaw::kStanley: return "stanley";
    case TrackingLaw::kDelayCompensated: return "delay_compensated";
  }
  return "?";
}

const char* ToString(TrackerFault f) {
  switch (f) {
    case TrackerFault::kNone: return "none";
    case TrackerFault::kGnssRejected: return "GNSS frame rejected (out of range)";
    case TrackerFault::kNonFiniteState: return "non-finite tracking state";
  }
  return "?";
}

void PathTrackerNode::Fail(TrackerFault f) {
  if (status_.fault == TrackerFault::kNone) status_.fault = f;
  ++status_.malformed_frames;
}

void PathTrackerConfig::Validate() const {
  RequireInRange("tracker.kp_per_m2", chained_form.kp_per_m2, 1e-6, 100.0);
  RequireInRange("tracker.kd_per_m", chained_form.kd_per_m, 1e-6, 100.0);
  RequireInRange("tracker.lookahead_m", pure_pursuit.lookahead_m, 0.1, 100.0);
  RequireInRange("tracker.stanley_gain_per_s", stanley.gain_per_s, 1e-3, 100.0);
  RequireInRange("tracker.stanley_softening_m_s", stanley.softening_m_s, 1e-3, 100.0);
  RequireInRange("tractor.wheelbase_m", wheelbase_m, 0.5, 10.0);
  RequireInRange("tractor.antenna_forward_m", antenna_forward_m, -10.0, 10.0);
  RequireInRange("tractor.antenna_height_m", antenna_height_m, 0.0, 10.0);
  RequireInRange("tracker.max_steer_deg", max_steer_deg, 1.0, 60.0);
  RequireInRange("tracker.gnss_timeout_s", ToSeconds(gnss_timeout_ns), 0.05, 10.0);
  RequireInRange("tracker.end_margin_m", end_margin_m, 0.0, 100.0);
  RequireInRange("tracker.prediction_s", prediction_s, -1.0, 3.0);
  RequireInRange("tracker.max_bandwidth_rad_s", max_bandwidth_rad_per_s, 0.0, 100.0);
  if (crab_window_s != 0.0) RequireInRange("tracker.crab_window_s", crab_window_s, 0.1, 5.0);
}

namespace {
PathTrackerConfig WithTractor(PathTrackerConfig c) {
  const double max_rad = DegToRad(c.max_steer_deg);
  c.chained_form.wheelbase_m = c.wheelbase_m;
  c.chained_form.max_steer_rad = max_rad;
  c.pure_pursuit.wheelbase_m = c.wheelbase_m;
  c.pure_pursuit.max_steer_rad = max_rad;
  c.stanley.max_steer_rad = max_rad;
  return c;
}
guidance::DelayCompensatedParams DelayParams(const PathTrackerConfig& c) {
  guidance::DelayCompensatedParams p;
  p.chained = c.chained_form;
  p.prediction_s = c.prediction_s < 0.0 ? 0.0 : c.prediction_s;
  p.max_bandwidth_rad_per_s = c.max_bandwidth_rad_per_s;
  return p;
}
}  // namespace

PathTrackerNode::PathTrackerNode(const PathTrackerConfig& config, const guidance::Path& path,
                                 const vehicle::LocalFrame& frame, can::CanPort& channel1)
    : config_((config.Validate(), WithTractor(config))),
      path_(path),
      frame_(frame),
      ch1_(&channel1),
      claim_(config.name, config.address, channel1),
      chained_(config_.chained_form),
      pursuit_(config_.pure_pursuit),
      stanley_(config_.stanley),
      delay_comp_(DelayParams(config_)) {
  if (path_.empty()) throw ConfigError("path: the path tracker needs a non-empty path");
  if (config_.law == TrackingLaw::kDelayCompensated && config_.crab_window_s > 0.0) crab_.emplace(config_.crab_window_s);
  if (config_.law == TrackingLaw::kDelayCompensated && config_.prediction_s < 0.0) {
    ThrowConfigError("tracker.prediction_s", "-1 (auto)",
                     "auto must be resolved to the steering loop's delay (sim::TrackerConfigFor) before the tracker starts");
  }
}

void PathTrackerNode::Tick(TimeNs now) {
  if (!started_) {
    started_ = true;
    claim_.Start(now);
  }
  can::Frame f;
  TimeNs ts = 0;
  bool new_position = false;
  while (ch1_->Receive(f, ts)) {
    claim_.OnFrame(f, ts);
    if (!f.extended) continue;
    switch (can::PgnOf(f.id)) {
      case can::kGnssPositionPgn: {
        const auto d = can::DecodeGnssPositionRapidUpdate(f);
        if (!d) {
          Fail(TrackerFault::kGnssRejected);
          break;
        }
        if (!d.value.latitude_deg || !d.value.longitude_deg) break;  // "not available"
        const auto p = frame_.Forward(*d.value.latitude_deg, *d.value.longitude_deg,
                                      frame_.origin().height_m + config_.antenna_height_m);
        east_m_ = p.east_m;
        north_m_ = p.north_m;
        have_position_ = true;
        position_time_ = ts;
        new_position = true;
        break;
      }
      case can::kVesselHeadingPgn: {
        const auto d = can::DecodeVesselHeading(f);
        if (!d) {
          Fail(TrackerFault::kGnssRejected);
          break;
        }
        if (!d.value.yaw_rad || d.value.reference != can::HeadingReference::kTrue) break;
        yaw_rad_ = *d.value.yaw_rad;
        have_heading_ = true;
        heading_time_ = ts;
        break;
      }
      case can::kSpeedPgn: {
        const auto d = can::DecodeSpeed(f);
        if (!d) {
          Fail(TrackerFault::kGnssRejected);
          break;
        }
        if (d.value.ground_speed_m_s) speed_m_s_ = *d.value.ground_speed_m_s;
        break;
      }
      default:
        break;
    }
  }
  const bool fresh = have_position_ && have_heading_ &&
                     now - position_time_ <= config_.gnss_timeout_ns &&
                     now - heading_time_ <= config_.gnss_timeout_ns;
  if (new_position && have_heading_ && !status_.finished && status_.fault == TrackerFault::kNone) Update();
  if (!std::isfinite(east_m_) || !std::isfinite(north_m_) || !std::isfinite(yaw_rad_) ||
      !std::isfinite(speed_m_s_) || !std::isfinite(target_rad_) || !std::isfinite(status_.lateral_m) ||
      !std::isfinite(status_.heading_error_rad)) {
    if (status_.fault == TrackerFault::kNone) status_.fault = TrackerFault::kNonFiniteState;
    target_rad_ = 0.0;
  }
  // A law that cannot steer (heading error beyond 90 deg, inside the turn centre) hands back
  // to the operator rather than driving on straight.
  status_.tracking = fresh && !status_.finished && status_.fault == TrackerFault::kNone &&
                     status_.law_status != guidance::TrackerStatus::kSingular;
  claim_.Tick(now);
  if (claim_.CanSend(now)) Send(now);
}

void PathTrackerNode::Update() {
  const double c = std::cos(yaw_rad_), sn = std::sin(yaw_rad_);
  const double rx = east_m_ - config_.antenna_forward_m * c;
  const double ry = north_m_ - config_.antenna_forward_m * sn;
  const auto proj = path_.Project(rx, ry, yaw_rad_, status_.s_m);
  status_.s_m = proj.point.s_m;
  status_.lateral_m = proj.lateral_m;
  status_.heading_error_rad = proj.heading_error_rad;
  if (proj.point.s_m >= path_.length_m() - config_.end_margin_m) {
    status_.finished = true;
    target_rad_ = 0.0;
    return;
  }
  guidance::TrackerOutputs out;
  switch (config_.law) {
    case TrackingLaw::kChainedForm:
      out = chained_.Step({proj.lateral_m, proj.heading_error_rad, proj.point.curvature_per_m,
                           proj.point.dcurvature_ds});
      break;
    case TrackingLaw::kPurePursuit: {
      const auto goal = path_.At(proj.point.s_m + config_.pure_pursuit.lookahead_m);
      out = pursuit_.Step({rx, ry, yaw_rad_, goal.x_m, goal.y_m});
      break;
    }
    case TrackingLaw::kStanley: {
      const double fx = rx + config_.wheelbase_m * c, fy = ry + config_.wheelbase_m * sn;
      const auto front = path_.Project(fx, fy, yaw_rad_, proj.point.s_m + config_.wheelbase_m);
      out = stanley_.Step({front.lateral_m, front.heading_error_rad, speed_m_s_});
      break;
    }
    case TrackingLaw::kDelayCompensated: {
      // With the crab estimate the law steers the course pose (yaw + beta): delay_compensated.h.
      double beta = 0.0;
      if (crab_) {
        crab_->Push(ToSeconds(position_time_), {rx, ry, yaw_rad_});
        beta = crab_->crab_rad();
      }
      out = delay_comp_.Step(path_, {rx, ry, yaw_rad_ + beta}, speed_m_s_, ToSeconds(position_time_), proj.point.s_m).out;
      break;
    }
  }
  status_.law_status = out.status;
  target_rad_ = out.steer_rad;
  ++status_.updates;
}

void PathTrackerNode::Send(TimeNs now) {
  status_.target_deg = status_.tracking ? RadToDeg(target_rad_) : 0.0;
  if (config_.output == CommandSource::kGuidance) {
    if (now < next_guidance_) return;
    next_guidance_ = now + Schedule(MessageId::kGuidanceSystemCommand).period_ns;
    const double kappa_per_km = status_.tracking ? 1e3 * std::tan(target_rad_) / config_.wheelbase_m : 0.0;
    const auto st = status_.tracking ? can::CurvatureCommandStatus::kIntendedForSteering
                                     : can::CurvatureCommandStatus::kNotIntendedForSteering;
    if (ch1_->Send(can::Encode(can::GuidanceSystemCommand{kappa_per_km, st}, claim_.address(),
                               config_.ecu_address),
                   now)) {
      ++status_.frames_sent;
    }
    return;
  }
  if (now < next_target_angle_) return;
  next_target_angle_ = now + Schedule(MessageId::kTargetAngle).period_ns;
  can::TargetAngle msg;
  msg.auto_steer_on = status_.tracking;
  msg.target_angle_deg = status_.target_deg;
  if (ch1_->Send(can::Encode(msg), now)) ++status_.frames_sent;
}

}  // namespace ehsteer::ecu
