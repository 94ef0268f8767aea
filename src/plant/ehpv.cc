#include "plant/ehpv.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::plant {

void EhpvParams::Validate() const {
  RequireInRange("ehpv.reaction_delay_s", reaction_delay_s, 0.0, 0.5);
  RequirePositive("ehpv.neutral_to_full_s", neutral_to_full_s);
  RequirePositive("ehpv.full_to_neutral_s", full_to_neutral_s);
  RequirePositive("ehpv.loop_time_constant_s", loop_time_constant_s);
  RequireInRange("ehpv.hysteresis_frac", hysteresis_frac, 0.0, 0.2);
  RequireInRange("ehpv.overlap_frac", overlap_frac, 0.0, 0.9);
  metering_area_mm2.Validate("ehpv.metering_area_mm2");
  RequirePositive("ehpv.meter_out_area_ratio", meter_out_area_ratio);
  RequirePositive("ehpv.compensator_dp_pa", compensator_dp_pa);
  pvp.Validate();
  RequirePositive("ehpv.hydraulic_diameter_m", hydraulic_diameter_m);
  RequireNonNegative("ehpv.leakage_m3_s_pa", leakage_m3_s_pa);
}

Ehpv::Ehpv(const EhpvParams& params) : params_(params) {
  params_.Validate();
  reaction_delay_ns_ = FromSeconds(params_.reaction_delay_s);
  outward_rate_ = 1.0 / params_.neutral_to_full_s;
  inward_rate_ = 1.0 / params_.full_to_neutral_s;
}

void Ehpv::Step(double command, bool block, TimeNs now, double dt_s) {
  double u = block || !std::isfinite(command) ? 0.0 : Clamp(command, -1.0, 1.0);
  if (u == 0.0 && last_command_ == 0.0 && pending_count_ == 0 && applied_command_ == 0.0 && spool_ == 0.0) {
    // Blocked or in neutral and settled (every step of an EPS run): the general step below
    // ends with spool_ = applied_command_ and changes nothing else.
    spool_ = applied_command_;
    flow_spool_ = spool_;
    return;
  }
  const double start = spool_;
  StepSpool(u, now, dt_s);
  flow_spool_ = exact_actuator_ ? 0.5 * (start + spool_) : spool_;
}

void Ehpv::StepSpool(double u, TimeNs now, double dt_s) {
  // The actuator reacts to a command after its reaction delay: queue changes only.
  if (u != last_command_) {
    last_command_ = u;
    if (pending_count_ == static_cast<int>(pending_.size())) {  // oldest is due first
      applied_command_ = pending_[pending_head_].command;
      pending_head_ = (pending_head_ + 1) % static_cast<int>(pending_.size());
      --pending_count_;
    }
    const int tail = (pending_head_ + pending_count_) % static_cast<int>(pending_.size());
    pending_[tail] = {now + reaction_delay_ns_, u};
    ++pending_count_;
  }
  while (pending_count_ > 0 && pending_[pending_head_].at <= now) {
    applied_command_ = pending_[pending_head_].command;
    pending_head_ = (pending_head_ + 1) % static_cast<int>(pending_.size());
    --pending_count_;
  }
  const double error = applied_command_ - spool_;
  if (std::fabs(error) <= 0.5 * params_.hysteresis_frac && applied_command_ != 0.0) return;
  const bool outward = error * spool_ > 0.0 || spool_ == 0.0;
  const double rate_limit = outward ? outward_rate_ : inward_rate_;
  const double tau = params_.loop_time_constant_s;
  const double rate = Clamp(error / tau, -rate_limit, rate_limit);
  double next = spool_ + rate * dt_s;
  if (exact_actuator_) {
    // Exact over the step: rate-limited until |error| = r tau, then the lag's exponential.
    if (dt_s != decay_dt_s_) {
      decay_dt_s_ = dt_s;
      decay_ = std::exp(-dt_s / tau);
    }
    const double dir = Sign(error);
    const double t_limited = (std::fabs(error) - rate_limit * tau) / rate_limit;
    if (t_limited <= 0.0) {
      next = applied_command_ - error * decay_;
    } else if (t_limited < dt_s) {
      next = applied_command_ - dir * rate_limit * tau * std::exp(-(dt_s - t_limited) / tau);
    }
  }
  // The centring spring returns the spool to neutral exactly when commanded to neutral.
  if ((error > 0.0 && next > applied_command_) || (error < 0.0 && next < applied_command_)) {
    next = applied_command_;
  }
  if (std::fabs(next - applied_command_) < 1e-12) next = applied_command_;
  spool_ = Clamp(next, -1.0, 1.0);
}

EhpvFlows Ehpv::Flows(const Oil& oil, double pump_flow_m3_s, double p_a_pa, double p_b_pa,
                      double p_tank_pa, double p_down_pa, double relief_pa) const {
  EhpvFlows f;
  const double leak_g = params_.leakage_m3_s_pa * oil.fluidity_ratio();
  const double s = std::fabs(flow_spool_);
  if (s != area_spool_) {  // the spool often holds still between commands: look up on change
    area_spool_ = s;
    area_m2_ = s > params_.overlap_frac ? params_.metering_area_mm2(s) * 1e-6 : 0.0;
  }
  const double area_in = area_m2_;
  if (area_in <= 0.0) {
    // Neutral: work ports sealed by the overlap, LS drained; small laminar leakage to tank.
    const SupplyState sup = SolveOpenCentreSupply(params_.pvp, pump_flow_m3_s, 0.0, 0.0, p_down_pa,
                                                  relief_pa, params_.compensated, params_.compensator_dp_pa);
    f.q_a_m3_s = -leak_g * (p_a_pa - p_tank_pa);
    f.q_b_m3_s = -leak_g * (p_b_pa - p_tank_pa);
    f.q_bypass_m3_s = sup.q_bypass_m3_s;
    f.supply_pressure_pa = sup.p_pump_pa;
    f.g_a_m3_s_pa = leak_g;
    f.g_b_m3_s_pa = leak_g;
    return f;
  }
  const bool extend = flow_spool_ > 0.0;
  const double p_in = extend ? p_a_pa : p_b_pa;
  const double p_out = extend ? p_b_pa : p_a_pa;
  if (cd_generation_ != oil.generation()) {  // Cd at the nominal margin, per temperature
    cd_generation_ = oil.generation();
    cd_ = oil.DischargeCoefficient(params_.hydraulic_diameter_m, params_.pvp.margin_pa);
    k_per_area_ = cd_ * std::sqrt(2.0 / oil.density());
  }
  const SupplyState sup =
      SolveOpenCentreSupply(params_.pvp, pump_flow_m3_s, k_per_area_ * area_in, p_in, p_down_pa,
                            relief_pa, params_.compensated, params_.compensator_dp_pa);
  const double q_in = sup.q_in_m3_s;
  const double q_out = oil.OrificeFlow(cd_, params_.meter_out_area_ratio * area_in, p_out - p_tank_pa);
  const double leak_in = leak_g * std::max(0.0, sup.p_pump_pa - p_in);
  const double leak_out = leak_g * (p_out - p_tank_pa);
  f.q_pump_used_m3_s = q_in;
  f.q_bypass_m3_s = sup.q_bypass_m3_s;
  f.supply_pressure_pa = sup.p_pump_pa;
  f.p_ls_pa = sup.p_ls_pa;
  const double g_in = sup.g_in_m3_s_pa;
  const double g_out =
      oil.OrificeConductance(cd_, params_.meter_out_area_ratio * area_in, p_out - p_tank_pa) + leak_g;
  if (extend) {
    f.q_a_m3_s = q_in + leak_in;
    f.q_b_m3_s = -q_out - leak_out;
    f.g_a_m3_s_pa = g_in;
    f.g_b_m3_s_pa = g_out;
  } else {
    f.q_b_m3_s = q_in + leak_in;
    f.q_a_m3_s = -q_out - leak_out;
    f.g_b_m3_s_pa = g_in;
    f.g_a_m3_s_pa = g_out;
  }
  return f;
}

}  // namespace ehsteer::plant
