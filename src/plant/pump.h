// Supply side of the steering circuit (docs/system.md 3): the fixed-displacement gear pump with its
// relief valve, and the PVG 32's open-centre pump-side module (PVP) that feeds the EHPV's work
// section and passes the surplus flow on to the hydrostatic valve. Theory: docs/plant.md.
//
// Gear pump
//   Inputs : ideal flow V n [m3/s] (the scenario's pump_flow_lpm), pump pressure p_P [Pa],
//            oil fluidity eta0/eta.
//   Output : delivered flow  Q_P = V n - C_l (eta0/eta) (p_P - p_T),  p_T = 0   (laminar slip)
//   The relief valve holds p_P <= relief_pressure_pa (callers clamp; flow above it goes to tank).
// Open-centre PVP (pressure-adjustment spool, fixed pump)
//   Inputs : delivered pump flow Q_P, load-sensing pressure p_LS (0 with the spool in neutral),
//            pressure downstream of the bypass p_D (the hydrostatic valve's supply port).
//   Output : pump pressure  p_P = max(p_D + p_n(Q_bp), p_LS + dp_m(Q_bp)),  capped at relief
//            p_n(Q)  = p_n0 + k_n Q        neutral (bypass) pressure drop
//            dp_m(Q) = dp_m0 + k_m Q       margin, rising with the bypass (surplus) flow
//            Q_bp    = Q_P - Q_in          surplus flow passed on to the hydrostatic valve
// Meter-in of the work section (PVB), spool edge conductance K = Cd A_in sqrt(2/rho):
//   uncompensated: Q_in = K sqrt(p_P - p_load)  with p_P from the PVP law above, p_LS = p_load
//                  (solved in closed form: the margin depends on Q_in through Q_bp)
//   compensated  : Q_in = min(K sqrt(dp_c), the uncompensated flow)  (the section's own
//                  compensator holds dp_c across the spool while the supply allows it)
//   pump-limited : Q_in <= Q_P;  relief: p_load + dp <= relief.
// Everything here is pure arithmetic: no state, no allocation.
#pragma once

#include <algorithm>
#include <cmath>

namespace ehsteer::plant {

struct PumpParams {
  double displacement_cc_rev = 9.0;               ///< Table 1 (thesis tractor pump)
  double leakage_m3_s_pa = 2.0e-13;               ///< C_l at the reference viscosity
  double relief_pressure_pa = 145.0 * 98'066.5;   ///< hydrostatic valve relief, 145 kgf/cm2
  double max_flow_lpm = 24.5;                     ///< HIL inverter-driven gear pump maximum
  void Validate() const;
};

struct PvpParams {
  double neutral_pressure_pa = 8.5e5;             ///< p_n0: bypass drop at zero flow, all spools neutral
  double neutral_slope_pa_per_lpm = 7.5e5 / 140.0;  ///< k_n: rising to 16 bar at 140 L/min
  double margin_pa = 8.5e5;                       ///< dp_m0: p_P - p_LS at zero bypass flow
  double margin_slope_pa_per_lpm = 7.5e5 / 140.0;   ///< k_m
  void Validate() const;
};

/// Shaft speed [rpm] that gives the ideal flow V n.
double GearPumpSpeedRpm(const PumpParams& p, double ideal_lpm);

struct SupplyState {
  double q_in_m3_s = 0.0;       ///< meter-in flow of the work section
  double q_bypass_m3_s = 0.0;   ///< surplus passed on to the hydrostatic valve
  double p_pump_pa = 0.0;
  double p_ls_pa = 0.0;         ///< load-sensing pressure (0: spool in neutral, LS drained)
  double dp_spool_pa = 0.0;     ///< drop across the meter-in edge
  /// -dQ_in/dp_load [m3/(s Pa)], >= 0: how the meter-in flow falls as the fed chamber's pressure
  /// rises (0 where the PVP's load sensing or the compensator holds the drop, or the pump limits).
  double g_in_m3_s_pa = 0.0;
};

/// Delivered gear-pump flow [m3/s] for the ideal flow V n at pump pressure p_P (never < 0).
inline double GearPumpFlow(const PumpParams& p, double ideal_m3_s, double p_pump_pa, double fluidity_ratio) {
  return std::max(0.0, ideal_m3_s - p.leakage_m3_s_pa * fluidity_ratio * std::max(0.0, p_pump_pa));
}

namespace pump_detail {

// The flow Q that satisfies Q = K sqrt(c + k (Qp - Q)) (0 if the bracket is <= 0 at Q = 0):
// Q^2 + K^2 k Q - K^2 (c + k Qp) = 0, positive root in the cancellation-free form.
inline double EdgeFixedPoint(double k_edge, double c_pa, double k_pa_s_m3, double q_pump) {
  const double rhs = c_pa + k_pa_s_m3 * q_pump;
  if (!(rhs > 0.0) || !(k_edge > 0.0)) return 0.0;
  const double a = k_edge * k_edge;
  const double b = a * k_pa_s_m3;
  return 2.0 * a * rhs / (b + std::sqrt(b * b + 4.0 * a * rhs));
}

}  // namespace pump_detail

/// Solves the PVP and the work section's meter-in for one spool opening.
/// `k_edge` = Cd A_in sqrt(2/rho) [m3/s per sqrt(Pa)] (0: spool inside its overlap),
/// `p_load` the fed chamber's pressure, `p_down` the hydrostatic valve's supply pressure.
/// Inline: it runs every plant step.
inline SupplyState SolveOpenCentreSupply(const PvpParams& pvp, double q_pump_m3_s, double k_edge,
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
  // Uncompensated edge: the larger of the two branches of the max() in the PVP law. The neutral
  // branch's fixed point is the larger only if its drop exceeds the LS branch's at q_ls (both
  // edge laws fall with Q): usually p_load > p_D and it is skipped (one square root per step).
  const double q_ls = pump_detail::EdgeFixedPoint(k_edge, pvp.margin_pa, k_m, qp);
  const double c_neutral = p_down_pa + pvp.neutral_pressure_pa - p_load_pa;
  double q = q_ls;
  double dp = pvp.margin_pa + k_m * (qp - q_ls);  // the drop at the fixed point: no division
  double g_in = 0.0;  // the LS branch's drop does not depend on p_load
  if (c_neutral + k_n * (qp - q_ls) > dp) {
    const double q_n = pump_detail::EdgeFixedPoint(k_edge, c_neutral, k_n, qp);
    if (q_n > q) {
      q = q_n;
      dp = c_neutral + k_n * (qp - q_n);
      // Q^2 + K^2 k_n Q = K^2 (c + k_n Qp), dc/dp_load = -1:  -dQ/dp_load = K^2 / (2 Q + K^2 k_n).
      g_in = k_edge * k_edge / (2.0 * q_n + k_edge * k_edge * k_n);
    }
  }
  if (q > qp) {  // pump-limited: the bypass has closed, the spool sets the pump pressure
    q = qp;
    dp = (qp / k_edge) * (qp / k_edge);
    g_in = 0.0;
  }
  if (p_load_pa + dp > relief_pa) {
    dp = std::max(0.0, relief_pa - p_load_pa);
    q = k_edge * std::sqrt(dp);
    g_in = dp > 0.0 ? 0.5 * k_edge / std::sqrt(dp) : 0.0;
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
  s.g_in_m3_s_pa = g_in;
  s.p_pump_pa = std::min(relief_pa, p_load_pa + dp);
  return s;
}

}  // namespace ehsteer::plant
