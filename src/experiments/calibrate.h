// Self-calibration of the EHPV steering through the steering ECU's valve side (docs/calibrate.md):
// the thesis's identification (2.4) run automatically, on the twin or on a tractor over CAN, by
// one node that speaks only CAN frames.
//
// Ports (the steering ECU's own, with its address and NAME; the ECU must not run meanwhile):
//   rx channel 2: Primary Steered Wheel Angle 0x105
//   tx channel 2: Auxiliary Valve Command PGN 65072 + valve number, every 10 ms ("block, 0 %"
//                 in every state but a motion, always after the end or an abort)
//   channel 1 and 2: address claim (ISO 11783-5) before anything else is sent.
// Sequence (each probe from rest; positions stay within centre +- limit):
//   1 dead band, per direction: set-point s held for probe_hold_s from rest, s = 20, 24, ...
//     until the wheel moves motion_threshold_deg the commanded way, then bisection to 1 unit:
//     db = the smallest s that moves.
//   2 static friction, per direction: a pulse of s for sf_duration_s from rest, then block; the
//     wheel "breaks away" when it moves motion_threshold_deg within pulse_watch_s. Bisection in
//     [db, 250] to 5 units: p = the smallest breaking pulse; sf_impulse = max over directions of
//     (p - db) (the controller adds the impulse to its dead-band set-point, which is >= a ~ db).
//   3 rates, per set-point and direction: from -start_deg (+start_deg) the set-point is stepped
//     on; the steady rate is the median of the slopes (y[i + n/2] - y[i]) / (t[i + n/2] - t[i])
//     of the n angle samples inside the window [-window_deg, +window_deg] (robust to a burst of
//     late samples); the valve blocks at the window's end. A set-point whose directions differ
//     by more than 10 % (or one gave no rate) is measured twice more; each direction's rate is
//     the median of its measurements (a hiccup moves one, a real asymmetry stays). max rate = the mean of
//     both directions' rates at the largest set-point.
//     Fit (FitValveTransform, identify.h):  setpoint = a exp(b rate) on both directions pooled
//     (the controller's transform is symmetric), and per direction (flow-gain asymmetry).
//   4 dead time by the rule of `identify deadtime` (sine-lag, the default): the closed loop of the
//     controller with the identified transform, dead-band term on, dead-time and impulse terms
//     off, follows centre + 5 sin(2 pi 0.25 t); tau_DT = the cross-correlation lag (metrics.h
//     LagS) of the measured angle behind the target over three periods after 2 s of run-in.
//     The loop runs in this node over the bus (the same rule as on the twin, not a second one).
// Safety: abort (valve blocked, reason kept) when the measured angle leaves centre +- limit, when
//   no wheel angle came for wheel_timeout_s, when the angle is "not available", non-finite or
//   beyond 45 deg, when the address is lost, when the wheel moves manual_input_deg with the valve
//   blocked (from when it came to rest after the block: under 2 deg/s after at least 0.3 s, at
//   most 2 s) or against the commanded direction (steering-wheel input), when a
//   motion does not end in its time, or on Abort() (SIGINT). No motion before Confirm().
// Tick never throws and allocates only when a probe result is recorded (a few hundred times per
// calibration, not per control step of a loop with a deadline budget).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "can/address_claim.h"
#include "can/can_port.h"
#include "common/time.h"
#include "control/steering_controller.h"
#include "ecu/steering_ecu.h"
#include "experiments/identify.h"
#include "experiments/scenario.h"

namespace ehsteer::experiments {

struct CalibrationOptions {
  double centre_deg = 0.0;        ///< --centre: the angle the limits are around
  double limit_deg = 15.0;        ///< --limit: |angle - centre| beyond this aborts
  double start_deg = 12.0;        ///< rate steps start at centre -+ this
  double window_deg = 4.0;        ///< rate window centre +- this; the valve blocks at its end
  std::vector<double> setpoints;  ///< --setpoints; empty: 40, 50, ... 250
  double motion_threshold_deg = 0.2;
  double probe_hold_s = 1.0;      ///< dead-band probe: set-point held at most this long
  double pulse_watch_s = 0.6;     ///< impulse probe: motion looked for this long after the pulse
  double settle_s = 0.4;          ///< valve blocked between probes
  double wheel_timeout_s = 0.2;   ///< --wheel-timeout (a loaded 2-core PC runs late; the PVED-CC blocks after 0.3 s)
  double manual_input_deg = 0.5;  ///< --manual-input: motion that is not the valve's
  double position_tolerance_deg = 0.6;
  double max_step_s = 20.0;       ///< a rate step that has not crossed its window by then: no rate
  bool dead_time = true;          ///< phase 4 (off: tau_dt_s stays the config's)
  void Validate() const;          ///< ConfigError naming the option (--limit, ...) and the value
};

/// One direction of steering: +1 = left (the measured angle grows; the controller's positive
/// set-point, extend when ecu.extend_is_left), -1 = right.
struct DirectionCalibration {
  explicit DirectionCalibration(int direction = 1) : sign(direction) {}
  int sign = 1;
  std::optional<double> dead_band_setpoint;  ///< smallest held set-point that moved the wheel
  std::optional<double> breakaway_pulse;     ///< smallest pulse that broke static friction
  std::vector<ValvePoint> points;            ///< set-point magnitude, steady rate magnitude
  ValveFit fit;
  std::optional<double> max_rate_deg_s;      ///< at the largest set-point
};

struct CalibrationSeries {
  std::vector<double> t_s, target_deg, measured_deg, setpoint;
};

struct CalibrationResult {
  bool completed = false;
  std::string abort_reason;  ///< empty when completed
  DirectionCalibration left{1}, right{-1};
  ValveFit fit;              ///< pooled: the controller's transform
  double max_rate_deg_s = 0.0;
  double sf_impulse = 0.0;
  std::optional<double> tau_dt_s;
  control::SteeringControllerParams controller;  ///< the config's, with the identified values
  CalibrationSeries sine;    ///< the dead-time loop's record
  CalibrationSeries all;     ///< every control step of the calibration (10 ms)
  int rate_repeats = 0;      ///< set-points measured again (their directions disagreed)
  double duration_s = 0.0;
  /// The wheel angles (0x105) while it steered: how many, and the longest time between two.
  /// A gap of several sensor periods (a stalled sensor, bus or host) delays the timing figures.
  std::uint64_t angle_frames = 0;
  double max_angle_gap_s = 0.0;
  /// True when the longest gap exceeds 20 ms and three times the mean: the dead time and the
  /// rates may be off and should be measured again.
  bool AngleGapSuspect() const;
};

enum class CalibratorState { kClaiming, kReady, kRunning, kDone, kAborted };
const char* ToString(CalibratorState s);

/// The calibration node. Call Tick(now) at least every millisecond.
class Calibrator {
 public:
  /// `ecu`: the steering ECU's configuration (address, NAME, valve number, plumbing, controller
  /// gains: kp_per_s and the rest of the loop the dead time is identified on).
  Calibrator(const CalibrationOptions& options, const ecu::SteeringEcuConfig& ecu, can::CanPort& channel1,
             can::CanPort& channel2);
  void Tick(TimeNs now);
  /// The operator's go: motion starts (only from kReady).
  void Confirm(TimeNs now);
  /// Stops at once, valve blocked, with this reason (e.g. SIGINT).
  void Abort(const char* reason);
  CalibratorState state() const { return state_; }
  bool finished() const { return state_ == CalibratorState::kDone || state_ == CalibratorState::kAborted; }
  double measured_deg() const { return angle_deg_; }
  bool have_angle() const { return have_angle_; }
  const std::string& phase() const { return phase_text_; }
  /// The results so far (all of them once finished()).
  const CalibrationResult& result() const { return result_; }
  int setpoint() const { return setpoint_; }
  std::uint64_t commands_sent() const { return commands_sent_; }

 private:
  enum class Phase { kDeadBand, kImpulse, kRates, kDeadTime, kEnd };
  enum class MoveKind { kSettle, kPosition, kHold, kPulse, kRate, kSine };
  struct Move {
    MoveKind kind = MoveKind::kSettle;
    int sign = 1;
    double setpoint = 0.0;  ///< magnitude
    double target_deg = 0.0;
    double duration_s = 0.0;
  };

  void Drain(TimeNs now);
  void Fail(const std::string& reason);
  void Control(TimeNs now);
  int StepMove(double t_s);
  void BeginMove(const Move& m, double t_s);
  void EndMove(bool moved, double t_s);
  void Plan();
  void PlanDeadBand();
  void PlanImpulse();
  void PlanRates();
  void Finish();
  void Send(TimeNs now, int setpoint);
  DirectionCalibration& Dir(int sign) { return sign > 0 ? result_.left : result_.right; }

  CalibrationOptions options_;
  ecu::SteeringEcuConfig ecu_;
  can::CanPort* ch1_;
  can::CanPort* ch2_;
  can::AddressClaimer claim1_, claim2_;
  bool started_ = false;
  CalibratorState state_ = CalibratorState::kClaiming;
  std::string phase_text_ = "claiming the address";
  // Wheel angle
  bool have_angle_ = false;
  double angle_deg_ = 0.0;
  TimeNs angle_time_ = 0;
  TimeNs confirm_time_ = 0;
  std::string pending_fault_;
  // Control
  TimeNs next_control_ = 0;
  TimeNs first_tick_ = -1;
  int setpoint_ = 0;
  std::uint64_t commands_sent_ = 0;
  // Plan
  Phase phase_ = Phase::kDeadBand;
  Move move_;
  bool move_active_ = false;
  bool after_settle_ = false;  ///< the settle ends a probe: run Plan's decision after it
  bool last_moved_ = false;
  double move_start_s_ = 0.0;
  double move_start_deg_ = 0.0;
  double settled_deg_ = 0.0;
  bool settled_ref_ = false;
  double settled_at_s_ = 0.0;
  double coast_ref_deg_ = 0.0;
  long pulse_commands_ = 0;
  int position_tries_ = 0;
  double in_tolerance_since_s_ = -1.0;
  // Search state per direction (index 0: extend, 1: retract)
  struct Search {
    double lo = 0.0, hi = 0.0;  ///< largest that did not move / smallest that moved
    bool have_hi = false;
    bool done = false;
    double next = 0.0;
  };
  /// The other direction's search unless it is done (then this one's again); sets search_dir_.
  Search& NextSearch();
  /// A move back to the centre when the wheel is more than kRecentreDeg off it (true: begun).
  bool RecentreForProbe(double t_s);
  Search search_[2];
  int search_dir_ = 0;
  std::size_t rate_index_ = 0;
  int repeats_ = 0;
  bool pair_checked_ = false;
  std::vector<double> reps_[2];
  int rate_sign_ = 1;
  bool rate_positioned_ = false;
  std::vector<double> window_t_, window_y_, slopes_;
  control::SteeringController loop_;
  double sine_start_s_ = 0.0;
  CalibrationResult result_;
};

/// Rule of the calibrated controller: the config's controller with the identified transform,
/// dead time, impulse and maximum rate.
control::SteeringControllerParams CalibratedController(const CalibrationResult& result);
/// The identified values as "controller.key=value" settings (ApplySettings, scenario.h).
std::vector<std::string> ControllerSettings(const CalibrationResult& result);
/// The controller config TOML (`ehsteer ecu --config` takes it as is); `origin` in a comment.
std::string ControllerConfigToml(const CalibrationResult& result, const std::string& origin);

struct TwinCalibrationOptions {
  CalibrationOptions calibration;
  double max_duration_s = 900.0;  ///< simulated time at most
};
/// Runs the Calibrator against the scenario's twin in process (HilRig without ECU, virtual
/// buses; the same node and frames as over CAN). Never throws on an abort: see result.
CalibrationResult CalibrateOnTwin(const Scenario& scenario, const TwinCalibrationOptions& options);

/// Writes <out_dir>/calibration.toml, calibration.md, calibration.json and the SVG plots
/// (rate per set-point and fits, residuals, dead-time sine). Returns the paths written; a plot
/// that cannot be drawn is noted in the report, not thrown.
std::vector<std::string> WriteCalibrationReport(const CalibrationResult& result, const std::string& out_dir,
                                                const std::string& origin, const std::string& extra_markdown = "");

}  // namespace ehsteer::experiments
