#include "plant/steering_plant.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/units.h"

namespace ehsteer::plant {

namespace {
const SteeringPlantParams& Validated(const SteeringPlantParams& p) {
  p.pump.Validate();
  p.hil_load.Validate();
  p.geometry.Validate(0.5 * p.cylinder.stroke_m);
  return p;
}
// The hydrostatic valve's parameters for the scheme: the explicit one integrates the EPS
// current loop's integral explicitly, as before.
HydrostaticValveParams ForScheme(HydrostaticValveParams h, IntegrationScheme scheme) {
  const bool implicit = scheme == IntegrationScheme::kLinearlyImplicit;
  h.motor.exact_current_loop = h.motor.exact_current_loop && implicit;
  h.implicit_spring = h.implicit_spring && implicit;
  return h;
}
}  // namespace

SteeringPlant::SteeringPlant(const SteeringPlantParams& params)
    : params_(Validated(params)),
      oil_(params.oil),
      ehpv_(params.ehpv),
      hydrostatic_(ForScheme(params.hydrostatic, params.scheme)),
      cylinder_(params.cylinder, params.oil.bulk_modulus_pa, params.pump.relief_pressure_pa),
      sensor_(params.sensor, params.geometry),
      implicit_(params.scheme == IntegrationScheme::kLinearlyImplicit) {
  ehpv_.set_exact_actuator(implicit_);
}

void SteeringPlant::SetAngle(double angle_deg) {
  auto& s = cylinder_.mutable_state();
  s.position_m = AngleToStrokeM(params_.geometry, angle_deg);
  s.velocity_m_s = 0.0;
}

const SteeringPlantOutputs& SteeringPlant::Step(const SteeringPlantInputs& in, TimeNs now,
                                                double dt_s) {
  const double relief = params_.pump.relief_pressure_pa;
  if (in.pump_flow_lpm != pump_flow_lpm_) {  // a scenario input: usually constant
    pump_flow_lpm_ = in.pump_flow_lpm;
    q_ideal_m3_s_ = LpmToM3s(Clamp(std::isfinite(in.pump_flow_lpm) ? in.pump_flow_lpm : 0.0, 0.0,
                                   params_.pump.max_flow_lpm));
  }
  const double q_pump = GearPumpFlow(params_.pump, q_ideal_m3_s_, out_.p_pump_pa, oil_.fluidity_ratio());
  const CylinderState& cs = cylinder_.state();

  ehpv_.Step(in.ehpv_command, in.ehpv_block || !in.automatic_mode, now, dt_s);
  EhpvFlows ef;
  if (in.automatic_mode) {
    ef = ehpv_.Flows(oil_, q_pump, cs.p_a_pa, cs.p_b_pa, 0.0, hydrostatic_supply_pa_, relief);
  }
  const double q_downstream = in.automatic_mode ? ef.q_bypass_m3_s : q_pump;
  const HydrostaticFlows hf = hydrostatic_.Flows(oil_, q_downstream, cs.p_a_pa, cs.p_b_pa, relief);
  hydrostatic_.Step(in.eps_torque_nm, hf.metering_flow_m3_s, hf.supply_pressure_pa, dt_s);
  hydrostatic_supply_pa_ = hf.supply_pressure_pa;

  CylinderInputs ci;
  ci.q_a_m3_s = ef.q_a_m3_s + hf.q_a_m3_s;
  ci.q_b_m3_s = ef.q_b_m3_s + hf.q_b_m3_s;
  ci.load_quadratic_n_s2_m2 = std::max(0.0, in.load_quadratic_n_s2_m2);
  ci.extra_static_n = std::max(0.0, in.extra_static_n);
  ci.extra_coulomb_n = std::max(0.0, in.extra_coulomb_n);
  if (implicit_) {
    ci.g_a_m3_s_pa = ef.g_a_m3_s_pa + hf.g_a_m3_s_pa;
    ci.g_b_m3_s_pa = ef.g_b_m3_s_pa + hf.g_b_m3_s_pa;
    ci.linearly_implicit = true;
  }
  cylinder_.Step(ci, oil_.fluidity_ratio(), dt_s);

  const CylinderState& s = cylinder_.state();
  out_.new_sample = sensor_.Step(s.position_m, now);
  out_.measured_angle_deg = sensor_.measured_deg();
  if (s.position_m != angle_position_m_) {  // a stuck cylinder keeps its angle: no asin
    angle_position_m_ = s.position_m;
    out_.angle_deg = StrokeToAngleDeg(params_.geometry, s.position_m);
  }
  out_.stroke_m = s.position_m;
  out_.velocity_m_s = s.velocity_m_s;
  out_.p_a_pa = s.p_a_pa;
  out_.p_b_pa = s.p_b_pa;
  out_.p_pump_pa = in.automatic_mode ? ef.supply_pressure_pa : hf.supply_pressure_pa;
  out_.p_ls_pa = ef.p_ls_pa;
  out_.pump_flow_lpm = M3sToLpm(q_pump);
  out_.spool = ehpv_.spool();
  out_.ehpv_flow_lpm = M3sToLpm(ef.q_pump_used_m3_s);
  out_.hydrostatic_flow_lpm = M3sToLpm(hf.metering_flow_m3_s);
  out_.load_force_n = s.load_force_n;
  out_.friction_force_n = s.friction_force_n;
  out_.column_deg = hydrostatic_.column_angle_deg();
  out_.deflection_deg = hydrostatic_.deflection_deg();
  out_.motor_torque_nm = hydrostatic_.motor_torque_nm();
  out_.motor_current_a = hydrostatic_.motor_current_a();
  return out_;
}

double SteeringPlant::StrokeMmPerDeg() const {
  return 1000.0 / AngleRateDegPerM(params_.geometry, 0.0);
}

double SteeringPlant::NominalColumnPerWheelDeg() const {
  return hydrostatic_.ColumnDegPerStrokeM(cylinder_.area()) * StrokeMmPerDeg() * 1e-3;
}

}  // namespace ehsteer::plant
