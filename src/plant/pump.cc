#include "plant/pump.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::plant {

void PumpParams::Validate() const {
  RequirePositive("pump.displacement_cc_rev", displacement_cc_rev);
  RequireInRange("pump.leakage_m3_s_pa", leakage_m3_s_pa, 0.0, 1e-10);
  RequireInRange("pump.relief_pressure_pa", relief_pressure_pa, 1e6, 5e7);
  RequirePositive("pump.max_flow_lpm", max_flow_lpm);
}

void PvpParams::Validate() const {
  RequireInRange("pvp.neutral_pressure_pa", neutral_pressure_pa, 0.0, 1e7);
  RequireInRange("pvp.neutral_slope_pa_per_lpm", neutral_slope_pa_per_lpm, 0.0, 1e6);
  RequireInRange("pvp.margin_pa", margin_pa, 1e4, 1e7);
  RequireInRange("pvp.margin_slope_pa_per_lpm", margin_slope_pa_per_lpm, 0.0, 1e6);
}

double GearPumpFlow(const PumpParams& p, double ideal_m3_s, double p_pump_pa, double fluidity_ratio) {
  return std::max(0.0, ideal_m3_s - p.leakage_m3_s_pa * fluidity_ratio * std::max(0.0, p_pump_pa));
}

double GearPumpSpeedRpm(const PumpParams& p, double ideal_lpm) {
  return 1000.0 * ideal_lpm / p.displacement_cc_rev;  // L/min over cc/rev -> rev/min
}

namespace {

// The flow Q that satisfies Q = K sqrt(c + k (Qp - Q)) (0 if the bracket is <= 0 at Q = 0):
// Q^2 + K^2 k Q - K^2 (c + k Qp) = 0, positive root in the cancellation-free form.
double EdgeFixedPoint(double k_edge, double c_pa, double k_pa_s_m3, double q_pump) {
  const double rhs = c_pa + k_pa_s_m3 * q_pump;
  if (!(rhs > 0.0) || !(k_edge > 0.0)) return 0.0;
  const double a = k_edge * k_edge;
  const double b = a * k_pa_s_m3;
  return 2.0 * a * rhs / (b + std::sqrt(b * b + 4.0 * a * rhs));
}

}  // namespace

SupplyState SolveOpenCentreSupply(const PvpParams& pvp, double q_pump_m3_s, double k_edge,
                                  double p_load_pa, double p_down_pa, double relief_pa,
                                  bool compensated, double compensator_dp_pa) {
  constexpr double kLpmPerM3s = 60'000.0;
  const double k_n = pvp.neutral_slope_pa_per_lpm * kLpmPerM3s;  // Pa per m3/s
  const double k_m = pvp.margin_slope_pa_per_lpm * kLpmPerM3s;
  const double qp = std::max(0.0, q_pump_m3_s);
  auto pvp_pressure = [&](double q_bp, double p_ls) {
    return std::min(relief_pa, std::max(p_down_pa + pvp.neutral_pressure_pa + k_n * q_bp,
                                         p_ls + pvp.margin_pa + k_m * q_bp));
  };
  SupplyState s;
  if (!(k_edge > 0.0)) {  // spool in neutral: LS drained to tank, all the flow passes on
    s.q_bypass_m3_s = qp;
    s.p_pump_pa = pvp_pressure(qp, 0.0);
    return s;
  }
  // Uncompensated edge: the larger of the two branches of the max() in the PVP law.
  const double q_ls = EdgeFixedPoint(k_edge, pvp.margin_pa, k_m, qp);
  const double q_neutral =
      EdgeFixedPoint(k_edge, p_down_pa + pvp.neutral_pressure_pa - p_load_pa, k_n, qp);
  double q = std::min(qp, std::max(q_ls, q_neutral));  // pump-limited: the bypass has closed
  double dp = (q / k_edge) * (q / k_edge);
  if (p_load_pa + dp > relief_pa) {
    dp = std::max(0.0, relief_pa - p_load_pa);
    q = k_edge * std::sqrt(dp);
  }
  s.p_ls_pa = p_load_pa;
  if (compensated) {
    const double q_c = k_edge * std::sqrt(compensator_dp_pa);
    if (q_c < q) {  // the section's compensator throttles the surplus pressure away
      s.q_in_m3_s = q_c;
      s.q_bypass_m3_s = qp - q_c;
      s.dp_spool_pa = compensator_dp_pa;
      s.p_pump_pa = pvp_pressure(s.q_bypass_m3_s, p_load_pa);
      return s;
    }
  }
  s.q_in_m3_s = q;
  s.q_bypass_m3_s = qp - q;
  s.dp_spool_pa = dp;
  s.p_pump_pa = std::min(relief_pa, p_load_pa + dp);
  return s;
}

}  // namespace ehsteer::plant
