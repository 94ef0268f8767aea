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

double GearPumpSpeedRpm(const PumpParams& p, double ideal_lpm) {
  return 1000.0 * ideal_lpm / p.displacement_cc_rev;  // L/min over cc/rev -> rev/min
}

}  // namespace ehsteer::plant
