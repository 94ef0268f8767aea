// Hydraulic oil: viscosity versus temperature, discharge coefficient versus flow regime, and
// the turbulent orifice equation used by every valve of the twin.
//
// Equations (docs/system.md 4.1; theory in docs/plant.md):
//   eta(theta) = eta0 * exp(-lambda * (theta - theta0))            dynamic viscosity [Pa s]
//   Re         = rho * v * d_h / eta,  v = sqrt(2 |dp| / rho)        orifice Reynolds number
//   Cd         = 1 / sqrt(k1 / Re + k2)                              discharge coefficient
//   Q          = Cd * A * sqrt(2 |dp| / rho) * sign(dp)              turbulent orifice flow
// Below dp_laminar_pa the orifice law is replaced by its secant (linear in dp), which keeps the
// flow continuous and the conductance finite at dp -> 0 (the physical laminar regime).
//   G = dQ/d(dp) = k / (2 sqrt|dp|) (turbulent), k / sqrt(dp_laminar) (secant)   conductance
#pragma once

#include <cmath>

namespace ehsteer::plant {

struct OilParams {
  double temperature_c = 40.0;           ///< the oil's temperature in this run [-30, 120] C
  double density_kg_m3 = 870.0;          ///< ISO VG 46 mineral oil
  double viscosity_ref_pa_s = 0.040;     ///< eta0 at temperature_ref_c (46 cSt)
  double temperature_ref_c = 40.0;       ///< theta0
  double viscosity_temp_coeff_per_k = 0.031;  ///< lambda (VG 46: 46 cSt at 40 C, ~7 cSt at 100 C)
  double bulk_modulus_pa = 2.0e8;        ///< effective: rubber hoses and entrained air
  double cd_k1 = 30.0;                   ///< laminar term of the Cd law
  double cd_k2 = 2.0;                    ///< turbulent limit: Cd -> 1/sqrt(k2) = 0.71
  double dp_laminar_pa = 0.5e5;          ///< below this the orifice law is linearised

  void Validate() const;
};

/// Oil properties at one temperature; recomputed only when the temperature changes.
class Oil {
 public:
  /// At params.temperature_c.
  explicit Oil(const OilParams& params);
  /// For a temperature that changes during a run (the run's own is params.temperature_c).
  void SetTemperature(double temperature_c);

  double temperature_c() const { return temperature_c_; }
  /// Changes whenever the temperature does: lets valves cache their Cd.
  int generation() const { return generation_; }
  double density() const { return params_.density_kg_m3; }
  double bulk_modulus() const { return params_.bulk_modulus_pa; }
  /// Dynamic viscosity at the current temperature [Pa s].
  double viscosity() const { return viscosity_; }
  /// viscosity_ref / viscosity: laminar leakage scales with this.
  double fluidity_ratio() const { return fluidity_ratio_; }
  /// Cd of an orifice of hydraulic diameter d_h at a pressure drop dp.
  double DischargeCoefficient(double hydraulic_diameter_m, double dp_pa) const;
  const OilParams& params() const { return params_; }

  /// Q [m3/s] through an orifice of area A [m2] with discharge coefficient cd at drop dp [Pa].
  double OrificeFlow(double cd, double area_m2, double dp_pa) const {
    if (area_m2 <= 0.0) return 0.0;
    const double k = cd * area_m2 * sqrt_2_over_rho_;
    const double adp = std::fabs(dp_pa);
    if (adp >= params_.dp_laminar_pa) return std::copysign(k * std::sqrt(adp), dp_pa);
    return k * dp_pa * inv_sqrt_dp_laminar_;
  }
  /// dQ/d(dp) of OrificeFlow [m3/(s Pa)], >= 0: k / (2 sqrt|dp|) on the turbulent branch, the
  /// secant k / sqrt(dp_lam) below dp_lam (what the linearly implicit pressure step divides by).
  double OrificeConductance(double cd, double area_m2, double dp_pa) const {
    if (area_m2 <= 0.0) return 0.0;
    const double k = cd * area_m2 * sqrt_2_over_rho_;
    const double adp = std::fabs(dp_pa);
    if (adp >= params_.dp_laminar_pa) return 0.5 * k / std::sqrt(adp);
    return k * inv_sqrt_dp_laminar_;
  }

 private:
  OilParams params_;
  double temperature_c_ = 0.0;
  int generation_ = 0;
  double viscosity_ = 0.0;
  double fluidity_ratio_ = 1.0;
  double sqrt_2_over_rho_ = 0.0;
  double inv_sqrt_dp_laminar_ = 0.0;
};

}  // namespace ehsteer::plant
