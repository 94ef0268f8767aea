// The digital twin of the steering hydraulics: pump, EHPV, hydrostatic valve with EPS,
// steering cylinder, load and wheel-angle sensor, wired as in docs/system.md 3.
//
// Inputs (SteeringPlantInputs): pump flow [L/min], automatic mode
//   (directional valve energised: pump flow passes the EHPV first), EHPV spool command
//   [-1, 1] and block, EPS motor torque command [N m], HIL load coefficient, extra resistance.
// State : EHPV spool; column, rotor; cylinder position, velocity, chamber pressures.
// Outputs (SteeringPlantOutputs): true and measured steered angle, pressures, flows, forces.
// Circuit per step: gear pump Q_P = V n - C_l p_P (plant/pump.h, p_P of the previous step) ->
// EHPV (automatic mode only): the open-centre PVP sets p_P from the load-sensing pressure and
// the EHPV meters in; the surplus passes on -> hydrostatic valve supply (its supply pressure of
// the previous step is the PVP's downstream pressure) -> its open centre to tank. Manual mode:
// all of Q_P to the hydrostatic valve, p_P = its supply pressure. Both valves' work ports are
// teed to the cylinder chambers. Flows are evaluated with the pressures at the start of the
// step; the cylinder then integrates pressures and motion (semi-implicit Euler).
// Integration schemes (docs/plant.md, Integration):
//   kLinearlyImplicit: chamber pressures linearly implicit in both valves' port conductances
//     g = -dq/dp and trapezoidal in the piston velocity, end stop implicit, friction at the
//     mean velocity, stops located within the step, trapezoidal position (cylinder.h); PVED-CC
//     actuator exact over the step and the EHPV flows at the mean spool (ehpv.h); centring
//     springs implicit and the EPS current loop exact (hydrostatic_valve.h). At 0.5 ms it is
//     at least as accurate as kExplicit at 0.2 ms (test/integration_study_test.cc).
//   kExplicit: the scheme before (explicit pressures, semi-implicit Euler mechanics), kept as
//     the reference of the step-size study; needs <= 0.2 ms.
// Step does no I/O and allocates nothing.
#pragma once

#include <limits>

#include "common/time.h"
#include "plant/cylinder.h"
#include "plant/ehpv.h"
#include "plant/geometry.h"
#include "plant/hydrostatic_valve.h"
#include "plant/load.h"
#include "plant/oil.h"
#include "plant/pump.h"
#include "plant/sensor.h"

namespace ehsteer::plant {

enum class IntegrationScheme { kLinearlyImplicit, kExplicit };

struct SteeringPlantParams {
  IntegrationScheme scheme = IntegrationScheme::kLinearlyImplicit;
  OilParams oil;
  PumpParams pump;
  EhpvParams ehpv;
  HydrostaticValveParams hydrostatic;
  CylinderParams cylinder;
  HilLoadParams hil_load;
  SteeringGeometryParams geometry;
  WheelAngleSensorParams sensor;
};

struct SteeringPlantInputs {
  double pump_flow_lpm = 19.3;
  bool automatic_mode = true;
  double ehpv_command = 0.0;  ///< signed spool command, set-point / 250
  bool ehpv_block = true;
  double eps_torque_nm = 0.0;  ///< EPS module's torque command (its current reference x Kt)
  double load_quadratic_n_s2_m2 = 0.0;
  double extra_static_n = 0.0;
  double extra_coulomb_n = 0.0;
};

struct SteeringPlantOutputs {
  double angle_deg = 0.0;           ///< true steered-wheel angle
  double measured_angle_deg = 0.0;  ///< sensor reading (held between samples)
  bool new_sample = false;
  double stroke_m = 0.0;
  double velocity_m_s = 0.0;
  double p_a_pa = 0.0;
  double p_b_pa = 0.0;
  double p_pump_pa = 0.0;
  double p_ls_pa = 0.0;             ///< load-sensing pressure at the PVP (0: EHPV in neutral)
  double pump_flow_lpm = 0.0;       ///< delivered by the gear pump (after its leakage)
  double spool = 0.0;
  double ehpv_flow_lpm = 0.0;       ///< meter-in flow of the EHPV
  double hydrostatic_flow_lpm = 0.0;
  double load_force_n = 0.0;
  double friction_force_n = 0.0;
  double column_deg = 0.0;
  double deflection_deg = 0.0;
  double motor_torque_nm = 0.0;    ///< EPS motor torque, Kt x current
  double motor_current_a = 0.0;
};

class SteeringPlant {
 public:
  explicit SteeringPlant(const SteeringPlantParams& params);
  const SteeringPlantOutputs& Step(const SteeringPlantInputs& in, TimeNs now, double dt_s);
  const SteeringPlantOutputs& outputs() const { return out_; }
  const SteeringPlantParams& params() const { return params_; }
  /// Puts the cylinder at a steered angle (at rest), e.g. for a test's initial condition.
  void SetAngle(double angle_deg);
  const Cylinder& cylinder() const { return cylinder_; }
  const HydrostaticValve& hydrostatic() const { return hydrostatic_; }
  /// Nominal column degrees per steered-wheel degree at the centre.
  double NominalColumnPerWheelDeg() const;
  double StrokeMmPerDeg() const;

 private:
  SteeringPlantParams params_;
  Oil oil_;
  Ehpv ehpv_;
  HydrostaticValve hydrostatic_;
  Cylinder cylinder_;
  WheelAngleSensor sensor_;
  SteeringPlantOutputs out_;
  double hydrostatic_supply_pa_ = 0.0;  // last step's, the PVP's downstream pressure
  double pump_flow_lpm_ = -1.0;         // input of the cached ideal flow
  double q_ideal_m3_s_ = 0.0;
  double angle_position_m_ = std::numeric_limits<double>::quiet_NaN();  // of out_.angle_deg
  bool implicit_ = true;  // params_.scheme == kLinearlyImplicit
};

}  // namespace ehsteer::plant
