#include "vt/vt_node.h"

#include <fmt/format.h>

#include <cmath>

#include "can/bit_timing.h"
#include "can/j1939.h"
#include "common/error.h"
#include "common/units.h"

namespace ehsteer::vt {

void VtNodeConfig::Validate() const {
  can::ValidateName(name);
  if (address > can::kMaxClaimableAddress) {
    ThrowConfigError("vt.address", fmt::format("{}", address), "must be 0..253");
  }
  if (ecu_address > can::kMaxClaimableAddress) {
    ThrowConfigError("vt.ecu_address", fmt::format("{}", ecu_address), "must be 0..253");
  }
  RequireInRange("vt.switch_period_s", ToSeconds(switch_period_ns), 0.01, 1.0);
  RequireInRange("vt.ecu_silent_s", ToSeconds(ecu_silent_ns), 0.05, 10.0);
  RequireInRange("vt.stale_s", ToSeconds(stale_ns), 0.05, 10.0);
  RequireInRange("vt.display_timeout_s", ToSeconds(display_timeout_ns), 0.1, 60.0);
  RequireInRange("vt.wheelbase_m", wheelbase_m, 0.5, 10.0);
  RequireInRange("vt.antenna_forward_m", antenna_forward_m, -10.0, 10.0);
  RequireInRange("vt.channel1_bit_rate_bps", channel1_bit_rate_bps, 10'000, 1'000'000);
  RequireInRange("vt.channel2_bit_rate_bps", channel2_bit_rate_bps, 10'000, 1'000'000);
  RequireInRange("vt.load_window_s", ToSeconds(load_window_ns), 0.1, 10.0);
  RequireInRange("vt.chart_period_s", ToSeconds(chart_period_ns), 0.01, 1.0);
  RequireInRange("vt.track_spacing_m", track_spacing_m, 0.01, 100.0);
}

const char* ToString(EngageState s) {
  switch (s) {
    case EngageState::kEngaged:
      return "engaged";
    case EngageState::kStandby:
      return "standby";
    case EngageState::kFault:
      return "fault";
  }
  return "?";
}

const char* DescribeReadiness(can::TwoBitStatus s) {
  switch (s) {
    case can::TwoBitStatus::kNo:
      return "not ready";
    case can::TwoBitStatus::kYes:
      return "ready";
    case can::TwoBitStatus::kError:
      return "error";
    case can::TwoBitStatus::kNotAvailable:
      return "not available";
  }
  return "undefined code";
}

const char* DescribeLimit(can::GuidanceLimitStatus s) {
  switch (s) {
    case can::GuidanceLimitStatus::kNotLimited:
      return "not limited";
    case can::GuidanceLimitStatus::kOperatorLimited:
      return "operator limited";
    case can::GuidanceLimitStatus::kLimitedHigh:
      return "limited at the right stop";
    case can::GuidanceLimitStatus::kLimitedLow:
      return "limited at the left stop";
    case can::GuidanceLimitStatus::kNonRecoverableFault:
      return "non-recoverable fault";
    case can::GuidanceLimitStatus::kNotAvailable:
      return "not available";
  }
  return "undefined code";
}

const char* DescribeExitReason(can::GuidanceExitReason r) {
  switch (r) {
    case can::GuidanceExitReason::kAllClear:
      return "all clear";
    case can::GuidanceExitReason::kRemoteCommandTimeout:
      return "remote command timed out";
    case can::GuidanceExitReason::kOutOfRange:
      return "input out of range";
    case can::GuidanceExitReason::kFunctionFault:
      return "function fault";
    case can::GuidanceExitReason::kNotAvailable:
      return "not available";
  }
  return "undefined exit code";
}

VtNode::VtNode(const VtNodeConfig& config, can::CanPort& channel1, can::CanPort* channel2,
               const guidance::Path& path, std::optional<vehicle::LocalFrame> frame)
    : config_(config),
      ch1_(&channel1),
      ch2_(channel2),
      path_(path),
      frame_(std::move(frame)),
      claim_(config.name, config.address, channel1) {
  config_.Validate();
  view_.path_known = !path_.empty() && frame_.has_value();
  view_.stale_ns = config_.stale_ns;
}

const ChartSample& VtNode::ChartAt(std::size_t i) const {
  return chart_[(chart_head_ + kChartCapacity - chart_count_ + i) % kChartCapacity];
}

const TrackPoint& VtNode::TrackAt(std::size_t i) const {
  return track_[(track_head_ + kTrackCapacity - track_count_ + i) % kTrackCapacity];
}

void VtNode::OnPosition(double lat_deg, double lon_deg, TimeNs ts) {
  if (!frame_) frame_.emplace(lat_deg, lon_deg, 0.0);  // no field origin: the first fix
  const vehicle::Enu e = frame_->Forward(lat_deg, lon_deg, frame_->origin().height_m);
  view_.east_m = {e.east_m, ts};
  view_.north_m = {e.north_m, ts};
  const TrackPoint& last = track_[(track_head_ + kTrackCapacity - 1) % kTrackCapacity];
  if (track_count_ == 0 ||
      std::hypot(e.east_m - last.east_m, e.north_m - last.north_m) >= config_.track_spacing_m) {
    track_[track_head_] = {e.east_m, e.north_m};
    track_head_ = (track_head_ + 1) % kTrackCapacity;
    if (track_count_ < kTrackCapacity) ++track_count_;
  }
  if (!view_.path_known || !view_.heading_deg.Heard()) return;
  // The rear-axle centre, as the tracker sees it: antenna - antenna_forward along the heading.
  const double yaw = can::YawFromHeading(DegToRad(view_.heading_deg.value));
  const double x = e.east_m - config_.antenna_forward_m * std::cos(yaw);
  const double y = e.north_m - config_.antenna_forward_m * std::sin(yaw);
  const guidance::Projection p = path_.Project(x, y, yaw, hint_s_m_);
  hint_s_m_ = p.point.s_m;
  view_.path_s_m = p.point.s_m;
  view_.cross_track_m = {p.lateral_m, ts};
}

void VtNode::OnChannel1(const can::Frame& f, TimeNs ts) {
  claim_.OnFrame(f, ts);
  bits_ch1_ += static_cast<std::uint64_t>(can::FrameBitLength(f));
  ++view_.frames_ch1;
  if (!f.extended) {
    if (f.id != can::kTargetAngleId) return;
    const auto d = can::DecodeTargetAngle(f);
    if (!d) {
      ++view_.malformed_frames;
      return;
    }
    view_.target_deg = {d.value.target_angle_deg, ts};
    view_.target_requested = d.value.auto_steer_on;
    return;
  }
  switch (can::PgnOf(f.id)) {
    case can::kSpeedPgn: {
      const auto d = can::DecodeSpeed(f);
      if (!d) {
        ++view_.malformed_frames;
      } else if (d.value.ground_speed_m_s) {
        view_.speed_m_s = {*d.value.ground_speed_m_s, ts};
      }
      return;
    }
    case can::kVesselHeadingPgn: {
      const auto d = can::DecodeVesselHeading(f);
      if (!d) {
        ++view_.malformed_frames;
      } else if (d.value.yaw_rad) {
        view_.heading_deg = {RadToDeg(can::HeadingFromYaw(*d.value.yaw_rad)), ts};
      }
      return;
    }
    case can::kGnssPositionPgn: {
      const auto d = can::DecodeGnssPositionRapidUpdate(f);
      if (!d) {
        ++view_.malformed_frames;
      } else if (d.value.latitude_deg && d.value.longitude_deg) {
        view_.latitude_deg = {*d.value.latitude_deg, ts};
        view_.longitude_deg = {*d.value.longitude_deg, ts};
        OnPosition(*d.value.latitude_deg, *d.value.longitude_deg, ts);
      }
      return;
    }
    case can::kGuidanceMachineStatusPgn: {
      if (can::SourceOf(f.id) != config_.ecu_address) return;
      const auto d = can::DecodeGuidanceMachineStatus(f);
      if (!d) {
        ++view_.malformed_frames;
        return;
      }
      view_.status = d.value;
      view_.machine_status = {0.0, ts};
      ecu_was_heard_ = true;
      if (view_.steered_from_curvature || !view_.steered_deg.Heard()) {
        if (d.value.estimated_curvature_per_km) {
          const double kappa = *d.value.estimated_curvature_per_km * 1e-3;  // 1/m, + left
          view_.steered_deg = {RadToDeg(std::atan(config_.wheelbase_m * kappa)), ts};
          view_.steered_from_curvature = true;
        }
      }
      return;
    }
    case can::kGuidanceSystemCommandPgn: {
      // Our own switch never comes back; another source's command is a tracker's request.
      if (can::SourceOf(f.id) == claim_.address()) return;
      const auto d = can::DecodeGuidanceSystemCommand(f);
      if (!d) {
        ++view_.malformed_frames;
        return;
      }
      const bool intended = d.value.status == can::CurvatureCommandStatus::kIntendedForSteering;
      if (f.dlc < 8) return;  // another VT's 3-byte switch carries no curvature
      view_.target_requested = intended && d.value.curvature_per_km.has_value();
      const double kappa = d.value.curvature_per_km.value_or(0.0) * 1e-3;
      view_.target_deg = {RadToDeg(std::atan(config_.wheelbase_m * kappa)), ts};
      return;
    }
    default:
      return;
  }
}

void VtNode::OnChannel2(const can::Frame& f, TimeNs ts) {
  bits_ch2_ += static_cast<std::uint64_t>(can::FrameBitLength(f));
  ++view_.frames_ch2;
  if (!f.extended) {
    if (f.id != can::kSteeredWheelAngleId) return;
    const auto d = can::DecodeSteeredWheelAngle(f);
    if (!d) {
      ++view_.malformed_frames;
    } else if (d.value.wheel_angle_deg) {
      view_.steered_deg = {*d.value.wheel_angle_deg, ts};
      view_.steered_from_curvature = false;
    }
    return;
  }
  const std::uint32_t pgn = can::PgnOf(f.id);
  if (pgn < can::kAuxValveCommandPgnBase ||
      pgn > can::kAuxValveCommandPgnBase + can::kMaxValveNumber)
    return;
  if (can::SourceOf(f.id) != config_.ecu_address) return;
  const auto d = can::DecodeAuxValveCommand(f);
  if (!d) {
    ++view_.malformed_frames;
    return;
  }
  view_.setpoint = {static_cast<double>(can::SetPointOf(d.value)), ts};
}

void VtNode::Drain() {
  can::Frame f;
  TimeNs ts = 0;
  while (ch1_->Receive(f, ts)) OnChannel1(f, ts);
  if (ch2_ == nullptr) return;
  while (ch2_->Receive(f, ts)) OnChannel2(f, ts);
}

void VtNode::SendSwitch(TimeNs now) {
  if (!claim_.CanSend(now)) {
    switch_pending_ = true;
    return;
  }
  // The thesis's OPUS A3 frame: PGN 44288 to the steering ECU, 3 bytes, 00 00 on/off.
  can::Frame f;
  f.id = can::ComposeId(can::kGuidanceSystemCommandPriority, can::kGuidanceSystemCommandPgn,
                        claim_.address(), config_.ecu_address);
  f.extended = true;
  f.dlc = can::kGuidanceSystemCommandMinDlc;
  f.data[0] = 0x00;
  f.data[1] = 0x00;
  f.data[2] = view_.switch_on ? 0x01 : 0x00;
  if (ch1_->Send(f, now)) {
    ++view_.switch_frames_sent;
    bits_ch1_ += static_cast<std::uint64_t>(can::FrameBitLength(f));
    switch_pending_ = false;
    next_switch_ = now + config_.switch_period_ns;
  } else {
    ++view_.tx_failures;
    switch_pending_ = true;  // retried on the next tick
  }
}

bool VtNode::RequestAutoSteer(bool on, TimeNs now, const char** why) {
  if (on && !view_.can_engage) {
    if (why) *why = view_.cannot_engage;
    return false;
  }
  view_.switch_on = on;
  if (on) view_.last_auto_off = "";
  SendSwitch(now);
  return true;
}

void VtNode::SetDisplays(int count, TimeNs now) {
  if (count <= 0 && displays_ > 0) displays_gone_since_ = now;
  if (count <= 0 && displays_gone_since_ < 0) displays_gone_since_ = now;
  displays_ = count;
  view_.display_connected = count > 0;
}

void VtNode::Derive(TimeNs now) {
  VtView& v = view_;
  using State = can::AddressClaimer::State;
  v.claim = claim_.state();
  v.address = claim_.address();
  const bool ecu_fresh =
      v.machine_status.Heard() && now - v.machine_status.time_ns <= config_.ecu_silent_ns;
  const auto& st = v.status;
  const bool ecu_fault =
      st.guidance_limit_status == can::GuidanceLimitStatus::kNonRecoverableFault ||
      st.steering_system_readiness == can::TwoBitStatus::kError;

  // Can the operator engage? (start disabled otherwise)
  if (v.claim == State::kCannotClaim) {
    v.cannot_engage = "the VT could not claim its address 0x38";
  } else if (!claim_.CanSend(now)) {
    v.cannot_engage = "the VT is claiming its address";
  } else if (!v.machine_status.Heard()) {
    v.cannot_engage = "steering ECU not heard yet (no Guidance Machine Status)";
  } else if (!ecu_fresh) {
    v.cannot_engage = "steering ECU silent (no Guidance Machine Status)";
  } else if (ecu_fault) {
    v.cannot_engage = "steering ECU in fault: press stop to reset";
  } else if (st.steering_system_readiness != can::TwoBitStatus::kYes) {
    v.cannot_engage = "steering ECU reports not ready";
  } else {
    v.cannot_engage = "";
  }
  v.can_engage = v.cannot_engage[0] == '\0';

  // The VT switches itself off (never on).
  if (v.switch_on && ecu_was_heard_ && !ecu_fresh) {
    v.switch_on = false;
    v.last_auto_off = "steering ECU went silent";
    SendSwitch(now);
  }
  if (v.switch_on && displays_ <= 0 && displays_gone_since_ >= 0 &&
      now - displays_gone_since_ >= config_.display_timeout_ns) {
    v.switch_on = false;
    v.last_auto_off = "no operator display connected";
    SendSwitch(now);
  }

  // The state shown.
  if (v.claim == State::kCannotClaim) {
    v.state = EngageState::kFault;
    v.reason = "the VT could not claim its address: it cannot switch auto-steer";
  } else if (!v.machine_status.Heard()) {
    v.state = EngageState::kStandby;
    v.reason = "waiting for the steering ECU";
  } else if (!ecu_fresh) {
    v.state = EngageState::kFault;
    v.reason = "steering ECU silent: no Guidance Machine Status";
  } else if (ecu_fault) {
    v.state = EngageState::kFault;
    v.reason = st.exit_reason == can::GuidanceExitReason::kRemoteCommandTimeout
                   ? "steering ECU fault: remote command timed out"
               : st.exit_reason == can::GuidanceExitReason::kOutOfRange
                   ? "steering ECU fault: input out of range"
               : st.exit_reason == can::GuidanceExitReason::kFunctionFault
                   ? "steering ECU fault: function fault"
                   : "steering ECU fault";
  } else if (st.steering_system_readiness != can::TwoBitStatus::kYes) {
    v.state = EngageState::kStandby;
    v.reason = "steering ECU not ready (no steered wheel angle?)";
  } else if (!v.switch_on) {
    v.state = EngageState::kStandby;
    v.reason = v.last_auto_off[0] != '\0' ? v.last_auto_off : "auto-steer off: press start";
  } else if (!Fresh(v.target_deg, now)) {
    v.state = EngageState::kStandby;
    v.reason = "no target angle from the path tracker";
  } else if (!v.target_requested) {
    v.state = EngageState::kStandby;
    v.reason = "path tracker not requesting steering (no GNSS, or path finished)";
  } else {
    v.state = EngageState::kEngaged;
    v.reason = st.guidance_limit_status == can::GuidanceLimitStatus::kLimitedHigh
                   ? "steering: limited at the right stop"
               : st.guidance_limit_status == can::GuidanceLimitStatus::kLimitedLow
                   ? "steering: limited at the left stop"
                   : "steering to the target angle";
  }
}

void VtNode::SampleChart(TimeNs now) {
  if (now < next_chart_) return;
  next_chart_ = now + config_.chart_period_ns;
  ChartSample s;
  s.t_ns = now;
  if (Fresh(view_.target_deg, now)) s.target_deg = view_.target_deg.value;
  if (Fresh(view_.steered_deg, now)) s.steered_deg = view_.steered_deg.value;
  chart_[chart_head_] = s;
  chart_head_ = (chart_head_ + 1) % kChartCapacity;
  if (chart_count_ < kChartCapacity) ++chart_count_;
}

void VtNode::UpdateLoad(TimeNs now) {
  if (window_start_ < 0) {
    window_start_ = now;
    bits_ch1_ = bits_ch2_ = 0;
    return;
  }
  const TimeNs span = now - window_start_;
  if (span < config_.load_window_ns) return;
  const double s = ToSeconds(span);
  view_.bus_load_ch1_pct =
      100.0 * static_cast<double>(bits_ch1_) / (config_.channel1_bit_rate_bps * s);
  if (ch2_ != nullptr) {
    view_.bus_load_ch2_pct =
        100.0 * static_cast<double>(bits_ch2_) / (config_.channel2_bit_rate_bps * s);
  }
  window_start_ = now;
  bits_ch1_ = bits_ch2_ = 0;
}

void VtNode::Tick(TimeNs now) {
  if (!started_) {
    started_ = true;
    claim_.Start(now);
    switch_pending_ = true;  // announce the (off) switch as soon as the address allows
  }
  Drain();
  claim_.Tick(now);
  UpdateLoad(now);
  view_.now_ns = now;
  Derive(now);
  if (switch_pending_ || now >= next_switch_) SendSwitch(now);
  SampleChart(now);
}

}  // namespace ehsteer::vt
