#include "plant/oil.h"

#include "common/error.h"

namespace ehsteer::plant {

void OilParams::Validate() const {
  RequireInRange("oil.temperature_c", temperature_c, -30.0, 120.0);
  RequirePositive("oil.density_kg_m3", density_kg_m3);
  RequirePositive("oil.viscosity_ref_pa_s", viscosity_ref_pa_s);
  RequireInRange("oil.temperature_ref_c", temperature_ref_c, -40.0, 150.0);
  RequireNonNegative("oil.viscosity_temp_coeff_per_k", viscosity_temp_coeff_per_k);
  RequireInRange("oil.bulk_modulus_pa", bulk_modulus_pa, 1e7, 3e9);
  RequireNonNegative("oil.cd_k1", cd_k1);
  RequirePositive("oil.cd_k2", cd_k2);
  RequirePositive("oil.dp_laminar_pa", dp_laminar_pa);
}

Oil::Oil(const OilParams& params) : params_(params) {
  params_.Validate();
  sqrt_2_over_rho_ = std::sqrt(2.0 / params_.density_kg_m3);
  inv_sqrt_dp_laminar_ = 1.0 / std::sqrt(params_.dp_laminar_pa);
  SetTemperature(params_.temperature_c);
}

void Oil::SetTemperature(double temperature_c) {
  temperature_c_ = temperature_c;
  ++generation_;
  viscosity_ = params_.viscosity_ref_pa_s *
               std::exp(-params_.viscosity_temp_coeff_per_k *
                        (temperature_c - params_.temperature_ref_c));
  fluidity_ratio_ = params_.viscosity_ref_pa_s / viscosity_;
}

double Oil::DischargeCoefficient(double hydraulic_diameter_m, double dp_pa) const {
  const double v = std::sqrt(2.0 * std::fabs(dp_pa) / params_.density_kg_m3);
  const double re = params_.density_kg_m3 * v * hydraulic_diameter_m / viscosity_;
  if (re <= 0.0) return 0.0;
  return 1.0 / std::sqrt(params_.cd_k1 / re + params_.cd_k2);
}

}  // namespace ehsteer::plant
