#include "experiments/scenario.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "common/error.h"

namespace ehsteer::experiments {

namespace {

using sim::LoadKind;
using sim::SteeringSystem;

// A key of the registry: how to set it from a TOML node and how to print it.
struct Key {
  std::string name;
  std::string type;
  std::function<void(const toml::node&, const std::string& where)> set;
  std::function<std::string()> get;
};

std::string Describe(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else {
    n.visit([&](auto&& v) { os << v; });
  }
  return os.str();
}

double NumberOf(const toml::node& n, const std::string& where) {
  if (auto v = n.as_floating_point()) return v->get();
  if (auto v = n.as_integer()) return static_cast<double>(v->get());
  ThrowConfigError(where, Describe(n), "must be a number");
}


class Registry {
 public:
  explicit Registry(Scenario& s, std::string base_dir = "") : s_(s), base_dir_(std::move(base_dir)) {
    Build();
  }
  const std::vector<Key>& keys() const { return keys_; }
  const Key* Find(const std::string& name) const {
    for (const auto& k : keys_) {
      if (k.name == name) return &k;
    }
    return nullptr;
  }

 private:
  void Number(const std::string& name, double* field, std::function<void()> after = {}) {
    keys_.push_back({name, "number",
                     [field, after](const toml::node& n, const std::string& where) {
                       const double v = NumberOf(n, where);
                       if (!std::isfinite(v)) ThrowConfigError(where, fmt::format("{}", v), "must be finite");
                       *field = v;
                       if (after) after();
                     },
                     [field] { return fmt::format("{}", *field); }});
  }
  void Seconds(const std::string& name, TimeNs* field) {
    keys_.push_back({name, "number",
                     [field](const toml::node& n, const std::string& where) {
                       const double v = NumberOf(n, where);
                       RequireInRange(where, v, 0.0, 1e6);
                       *field = FromSeconds(v);
                     },
                     [field] { return fmt::format("{}", ToSeconds(*field)); }});
  }
  void Bool(const std::string& name, bool* field) {
    keys_.push_back({name, "bool",
                     [field](const toml::node& n, const std::string& where) {
                       auto b = n.as_boolean();
                       if (!b) ThrowConfigError(where, Describe(n), "must be true or false");
                       *field = b->get();
                     },
                     [field] { return *field ? std::string("true") : std::string("false"); }});
  }
  void Integer(const std::string& name, int* field, int lo, int hi) {
    keys_.push_back({name, "integer",
                     [field, lo, hi](const toml::node& n, const std::string& where) {
                       auto i = n.as_integer();
                       if (!i) ThrowConfigError(where, Describe(n), "must be an integer");
                       if (i->get() < lo || i->get() > hi) {
                         ThrowConfigError(where, fmt::format("{}", i->get()),
                                          fmt::format("must be in [{}, {}]", lo, hi));
                       }
                       *field = static_cast<int>(i->get());
                     },
                     [field] { return fmt::format("{}", *field); }});
  }
  void String(const std::string& name, std::function<void(const std::string&, const std::string&)> set,
              std::function<std::string()> get) {
    keys_.push_back({name, "string",
                     [set](const toml::node& n, const std::string& where) {
                       auto str = n.as_string();
                       if (!str) ThrowConfigError(where, Describe(n), "must be a string");
                       set(where, str->get());
                     },
                     get});
  }

  // A string key naming one of a fixed set of values.
  template <typename E>
  void Enum(const std::string& name, E* field, std::vector<std::pair<std::string, E>> names) {
    String(
        name,
        [field, names](const std::string& where, const std::string& v) {
          std::string allowed;
          for (const auto& [text, value] : names) {
            if (v == text) {
              *field = value;
              return;
            }
            allowed += (allowed.empty() ? "\"" : ", \"") + text + "\"";
          }
          ThrowConfigError(where, "\"" + v + "\"", "must be one of " + allowed);
        },
        [field, names] {
          for (const auto& [text, value] : names) {
            if (*field == value) return text;
          }
          return std::string("?");
        });
  }

  void Build() {
    auto& c = s_.sim;
    String("name", [&c](const std::string&, const std::string& v) { c.name = v; }, [&c] { return c.name; });
    String("description", [this](const std::string&, const std::string& v) { s_.description = v; },
           [this] { return s_.description; });
    Enum("system", &c.system, {{"ehpv", SteeringSystem::kEhpv}, {"eps", SteeringSystem::kEps}});
    Number("duration_s", &c.duration_s);
    Number("pump_flow_lpm", &c.pump_flow_lpm);
    Number("oil_temperature_c", &c.oil_temperature_c);
    Number("initial_angle_deg", &c.initial_angle_deg);
    Number("sim.plant_step_s", &c.plant_step_s);
    Number("sim.log_period_s", &c.log_period_s);
    Number("sim.ecu_phase_s", &c.ecu_phase_s);
    Number("metrics.start_s", &s_.metrics_start_s);
    Number("metrics.first_motion_threshold_deg", &s_.first_motion_threshold_deg);

    Enum("target.kind", &c.target.kind,
         {{"constant", sim::TargetKind::kConstant}, {"step", sim::TargetKind::kStep}, {"sine", sim::TargetKind::kSine}});
    Number("target.amplitude_deg", &c.target.amplitude_deg);
    Number("target.frequency_hz", &c.target.frequency_hz);
    Number("target.start_s", &c.target.start_s);
    Number("target.offset_deg", &c.target.offset_deg);

    Enum("load.kind", &c.load.kind,
         {{"none", LoadKind::kNone}, {"hil", LoadKind::kHil}, {"coulomb", LoadKind::kCoulomb},
          {"field", LoadKind::kField}});
    Number("load.orifice_area_mm2", &c.load.orifice_area_mm2);
    Number("load.peak_load_n", &c.load.peak_load_n);
    Number("load.force_n", &c.load.force_n);
    auto& hl = c.plant.hil_load;
    Number("load.cylinder_bore_m", &hl.cylinder_bore_m);
    Number("load.cylinder_rod_m", &hl.cylinder_rod_m);
    Number("load.discharge_coefficient", &hl.discharge_coefficient);
    Number("load.seal_static_friction_n", &hl.seal_static_friction_n);
    Number("load.seal_coulomb_friction_n", &hl.seal_coulomb_friction_n);

    auto& k = c.ecu.controller;
    Number("controller.kp_per_s", &k.kp_per_s);
    Number("controller.max_rate_deg_s", &k.max_rate_deg_s);
    Number("controller.max_setpoint", &k.max_setpoint);
    Bool("controller.dead_time", &k.dead_time_enabled);
    Number("controller.tau_dt_s", &k.tau_dt_s, [this] { s_.tau_dt_given = true; });
    String("controller.tau_dt_method",
           [this](const std::string& where, const std::string& v) { s_.tau_dt_method = ParseDeadTimeMethod(where, v); },
           [this] { return ToString(s_.tau_dt_method); });
    Bool("controller.dead_band", &k.dead_band_enabled);
    Number("controller.transform_a", &k.transform_a);
    Number("controller.transform_b_per_deg_s", &k.transform_b_per_deg_s);
    Bool("controller.static_friction", &k.static_friction_enabled);
    Number("controller.sf_threshold_deg", &k.sf_threshold_deg);
    Number("controller.sf_impulse", &k.sf_impulse);
    Number("controller.sf_duration_s", &k.sf_duration_s);
    Bool("controller.low_pass", &k.low_pass_enabled);
    Number("controller.low_pass_cutoff_hz", &k.low_pass_cutoff_hz);
    Number("controller.target_rate_filter_s", &k.target_rate_filter_s);

    Seconds("ecu.control_period_s", &c.ecu.control_period_ns);
    Seconds("ecu.target_timeout_s", &c.ecu.target_timeout_ns);
    Seconds("ecu.wheel_angle_timeout_s", &c.ecu.wheel_angle_timeout_ns);
    Number("ecu.max_wheel_angle_deg", &c.ecu.max_wheel_angle_deg);
    Bool("ecu.extend_is_left", &c.ecu.extend_is_left);
    Enum("ecu.command_source", &c.ecu.command_source,
         {{"target_angle", ecu::CommandSource::kTargetAngle}, {"guidance", ecu::CommandSource::kGuidance}});
    Number("ecu.wheelbase_m", &c.ecu.wheelbase_m);
    Number("ecu.max_steer_angle_deg", &c.ecu.max_steer_angle_deg);
    Seconds("ecu.guidance_timeout_s", &c.ecu.guidance_timeout_ns);
    Seconds("pved.command_timeout_s", &c.pved.command_timeout_ns);

    auto& e = c.eps.controller;
    Number("eps.column_per_wheel_deg", &e.column_per_wheel_deg);
    Number("eps.kp_nm_per_deg", &e.kp_nm_per_deg);
    Number("eps.ki_nm_per_deg_s", &e.ki_nm_per_deg_s);
    Number("eps.kd_nm_s_per_deg", &e.kd_nm_s_per_deg);
    Number("eps.derivative_filter_s", &e.derivative_filter_s);
    Number("eps.integral_limit_nm", &e.integral_limit_nm);
    Number("eps.thermal_time_constant_s", &e.thermal_time_constant_s);
    Seconds("eps.control_period_s", &c.eps.control_period_ns);
    Seconds("eps.latency_s", &c.eps.latency_ns);
    Seconds("eps.target_timeout_s", &c.eps.target_timeout_ns);
    auto& h = c.plant.hydrostatic;
    auto& mo = h.motor;
    // The module is configured for its motor and gears: these keys set the plant and the module.
    Number("eps.motor_peak_torque_nm", &mo.peak_torque_nm, [&c] { c.eps.controller.peak_torque_nm = c.plant.hydrostatic.motor.peak_torque_nm; });
    Number("eps.motor_continuous_torque_nm", &mo.continuous_torque_nm,
           [&c] { c.eps.controller.continuous_torque_nm = c.plant.hydrostatic.motor.continuous_torque_nm; });
    Number("eps.gear_ratio", &h.gear_ratio, [&c] { c.eps.controller.gear_ratio = c.plant.hydrostatic.gear_ratio; });
    Number("eps.motor_supply_voltage_v", &mo.supply_voltage_v);
    Number("eps.motor_no_load_speed_rpm", &mo.no_load_speed_rpm);
    Number("eps.motor_rated_power_w", &mo.rated_power_w);
    Number("eps.motor_rotor_inertia_kg_m2", &mo.rotor_inertia_kg_m2);
    Number("eps.motor_electrical_time_constant_s", &mo.electrical_time_constant_s);
    Number("eps.motor_current_loop_bandwidth_hz", &mo.current_loop_bandwidth_hz);
    Number("eps.gear_efficiency", &h.gear_efficiency);
    Number("eps.backlash_deg", &h.backlash_deg);
    Number("eps.link_stiffness_nm_per_rad", &h.link_stiffness_nm_per_rad);
    Number("eps.link_damping_nm_s_rad", &h.link_damping_nm_s_rad);
    Number("eps.gear_damping_nm_s_rad", &h.gear_damping_nm_s_rad);

    Number("hydrostatic.overlap_deg", &h.overlap_deg);
    Number("hydrostatic.max_deflection_deg", &h.max_deflection_deg);
    Number("hydrostatic.bypass_closed_deg", &h.bypass_closed_deg);
    Number("hydrostatic.bypass_area_mm2", &h.bypass_area_mm2);
    Number("hydrostatic.metering_area_max_mm2", &h.metering_area_max_mm2);
    Number("hydrostatic.displacement_cc_rev", &h.displacement_cc_rev);
    Number("hydrostatic.hydraulic_diameter_m", &h.hydraulic_diameter_m);
    Number("hydrostatic.spring_nm_per_deg", &h.spring_nm_per_deg);
    Number("hydrostatic.spring_preload_nm", &h.spring_preload_nm);
    Number("hydrostatic.column_inertia_kg_m2", &h.column_inertia_kg_m2);
    Number("hydrostatic.column_friction_nm", &h.column_friction_nm);
    Number("hydrostatic.pressure_friction_nm_per_mpa", &h.pressure_friction_nm_per_mpa);
    Number("hydrostatic.column_damping_nm_s_rad", &h.column_damping_nm_s_rad);

    auto& v = c.plant.ehpv;
    Number("ehpv.reaction_delay_s", &v.reaction_delay_s);
    Number("ehpv.neutral_to_full_s", &v.neutral_to_full_s);
    Number("ehpv.full_to_neutral_s", &v.full_to_neutral_s);
    Number("ehpv.loop_time_constant_s", &v.loop_time_constant_s);
    Number("ehpv.hysteresis_frac", &v.hysteresis_frac);
    Number("ehpv.overlap_frac", &v.overlap_frac);
    Number("ehpv.meter_out_area_ratio", &v.meter_out_area_ratio);
    Number("ehpv.compensator_dp_pa", &v.compensator_dp_pa);
    Number("ehpv.hydraulic_diameter_m", &v.hydraulic_diameter_m);
    Number("ehpv.leakage_m3_s_pa", &v.leakage_m3_s_pa);

    auto& y = c.plant.cylinder;
    Number("cylinder.piston_diameter_m", &y.piston_diameter_m);
    Number("cylinder.rod_diameter_m", &y.rod_diameter_m);
    Number("cylinder.stroke_m", &y.stroke_m);
    Number("cylinder.dead_volume_m3", &y.dead_volume_m3);
    Number("cylinder.moving_mass_kg", &y.moving_mass_kg);
    Number("cylinder.static_friction_n", &y.static_friction_n);
    Number("cylinder.coulomb_friction_n", &y.coulomb_friction_n);
    Number("cylinder.stribeck_velocity_m_s", &y.stribeck_velocity_m_s);
    Number("cylinder.viscous_n_s_m", &y.viscous_n_s_m);
    Number("cylinder.internal_leakage_m3_s_pa", &y.internal_leakage_m3_s_pa);

    auto& o = c.plant.oil;
    Number("oil.density_kg_m3", &o.density_kg_m3);
    Number("oil.viscosity_ref_pa_s", &o.viscosity_ref_pa_s);
    Number("oil.temperature_ref_c", &o.temperature_ref_c);
    Number("oil.viscosity_temp_coeff_per_k", &o.viscosity_temp_coeff_per_k);
    Number("oil.bulk_modulus_pa", &o.bulk_modulus_pa);
    Number("oil.cd_k1", &o.cd_k1);
    Number("oil.cd_k2", &o.cd_k2);
    Number("oil.dp_laminar_pa", &o.dp_laminar_pa);

    Number("pump.relief_pressure_pa", &c.plant.pump.relief_pressure_pa);
    Number("pump.max_flow_lpm", &c.plant.pump.max_flow_lpm);
    Number("geometry.arm_length_m", &c.plant.geometry.arm_length_m);

    auto& n = c.plant.sensor;
    Number("sensor.span_m", &n.span_m);
    Integer("sensor.adc_bits", &n.adc_bits, 4, 24);
    Number("sensor.noise_std_deg", &n.noise_std_deg);
    Number("sensor.sample_period_s", &n.sample_period_s);
    Seed("sensor.seed", &n.seed);

    // Field tests (sim/field.h, docs/scenarios.md "Field tests")
    auto& f = c.field;
    Bool("field.enabled", &f.enabled);
    Number("field.speed_kmh", &f.speed_kmh);
    Number("field.origin_lat_deg", &f.origin_lat_deg);
    Number("field.origin_lon_deg", &f.origin_lon_deg);
    Number("field.origin_height_m", &f.origin_height_m);
    Number("field.initial_lateral_m", &f.initial_lateral_m);
    Number("field.initial_heading_deg", &f.initial_heading_deg);
    Number("field.rtk_outage_start_s", &f.rtk_outage_start_s);
    Number("field.rtk_outage_duration_s", &f.rtk_outage_duration_s);
    Number("field.load_variation_frac", &f.load_variation_frac);
    Number("field.load_variation_correlation_s", &f.load_variation_correlation_s);
    Seed("field.load_seed", &f.load_seed);
    auto& tr = f.tractor;
    Number("tractor.wheelbase_m", &tr.wheelbase_m);
    Number("tractor.antenna_forward_m", &tr.antenna_forward_m);
    Number("tractor.antenna_height_m", &tr.antenna_height_m);
    Bool("tractor.disturbances", &tr.disturbances_enabled);
    Number("tractor.lateral_slip_std_m_s", &tr.lateral_slip_std_m_s);
    Number("tractor.lateral_slip_correlation_s", &tr.lateral_slip_correlation_s);
    Number("tractor.yaw_rate_noise_std_rad_s", &tr.yaw_rate_noise_std_rad_s);
    Number("tractor.yaw_rate_noise_correlation_s", &tr.yaw_rate_noise_correlation_s);
    Seed("tractor.seed", &tr.seed);
    auto& g = f.gnss;
    Number("gnss.period_s", &g.gnss.period_s);
    Number("gnss.latency_s", &g.gnss.latency_s);
    Number("gnss.rtk_horizontal_std_m", &g.gnss.rtk_horizontal_std_m);
    Number("gnss.rtk_vertical_std_m", &g.gnss.rtk_vertical_std_m);
    Number("gnss.float_horizontal_std_m", &g.gnss.float_horizontal_std_m);
    Number("gnss.float_vertical_std_m", &g.gnss.float_vertical_std_m);
    Number("gnss.float_correlation_s", &g.gnss.float_correlation_s);
    Seed("gnss.seed", &g.gnss.seed);
    Seconds("gnss.publish_period_s", &g.publish_period_ns);
    Bool("gnss.dead_reckoning", &g.dead_reckoning);
    Number("gnss.speed_noise_std_mps", &g.speed_noise_std_mps);
    Number("ins.period_s", &g.ins.period_s);
    Number("ins.gyro_bias_deg_h", &g.ins.gyro_bias_deg_h);
    Number("ins.angle_random_walk_deg_rt_h", &g.ins.angle_random_walk_deg_rt_h);
    Number("ins.heading_noise_std_deg", &g.ins.heading_noise_std_deg);
    Number("ins.gnss_aiding_time_constant_s", &g.ins.gnss_aiding_time_constant_s);
    Seed("ins.seed", &g.ins.seed);
    auto& ps = f.path;
    Enum("path.kind", &ps.kind,
         {{"none", sim::PathKind::kNone}, {"test1", sim::PathKind::kTest1},
          {"test2", sim::PathKind::kTest2}, {"file", sim::PathKind::kFile}});
    String("path.file",
           [this, &ps](const std::string&, const std::string& v) {
             namespace fs = std::filesystem;
             // Relative to the scenario file's folder (from a file) or to the working directory.
             ps.file = fs::path(v).is_relative() && !base_dir_.empty() ? (fs::path(base_dir_) / v).string() : v;
           },
           [&ps] { return ps.file; });
    Number("path.corner_radius_m", &ps.corner_radius_m);
    Number("path.line_length_m", &ps.test1.line_length_m);
    Number("path.turn_radius_m", &ps.test1.turn_radius_m);
    Number("path.length_m", &ps.test2.length_m);
    auto& tk = f.tracker;
    Enum("tracker.law", &tk.law,
         {{"chained_form", ecu::TrackingLaw::kChainedForm},
          {"pure_pursuit", ecu::TrackingLaw::kPurePursuit},
          {"stanley", ecu::TrackingLaw::kStanley}});
    Number("tracker.kp_per_m2", &tk.chained_form.kp_per_m2);
    Number("tracker.kd_per_m", &tk.chained_form.kd_per_m);
    Number("tracker.lookahead_m", &tk.pure_pursuit.lookahead_m);
    Number("tracker.stanley_gain_per_s", &tk.stanley.gain_per_s);
    Number("tracker.stanley_softening_mps", &tk.stanley.softening_mps);
    Number("tracker.max_steer_deg", &tk.max_steer_deg);
    Enum("tracker.output", &tk.output,
         {{"target_angle", ecu::CommandSource::kTargetAngle}, {"guidance", ecu::CommandSource::kGuidance}});
    Seconds("tracker.gnss_timeout_s", &tk.gnss_timeout_ns);
    Number("tracker.end_margin_m", &tk.end_margin_m);
    Integer("repetitions", &s_.repetitions, 1, 100);
  }

  void Seed(const std::string& name, unsigned* field) {
    keys_.push_back({name, "integer",
                     [field](const toml::node& node, const std::string& where) {
                       auto i = node.as_integer();
                       if (!i || i->get() < 0 || i->get() > 0xFFFFFFFFLL) {
                         ThrowConfigError(where, Describe(node), "must be an integer in [0, 4294967295]");
                       }
                       *field = static_cast<unsigned>(i->get());
                     },
                     [field] { return fmt::format("{}", *field); }});
  }

  Scenario& s_;
  std::string base_dir_;
  std::vector<Key> keys_;
};

void Walk(const toml::table& table, const std::string& prefix, const Registry& reg,
          const std::string& origin) {
  for (const auto& [name, node] : table) {
    const std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    if (const auto* sub = node.as_table()) {
      Walk(*sub, key, reg, origin);
      continue;
    }
    const Key* k = reg.Find(key);
    if (!k) {
      throw ConfigError(fmt::format("{}: unknown key {} = {} (see `ehsteer keys` for every key)",
                                    origin, key, Describe(node)));
    }
    try {
      k->set(node, key);
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("{}: {}", origin, e.what()));
    }
  }
}

void Finish(Scenario& s) {
  try {
    s.sim.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", s.path.empty() ? "scenario" : s.path, e.what()));
  }
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& origin) {
  Scenario s;
  s.path = origin;
  toml::table table;
  try {
    table = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin, b.line, b.column,
                                  e.description()));
  }
  Registry reg(s, std::filesystem::path(origin).parent_path().string());
  Walk(table, "", reg, origin);
  Finish(s);
  return s;
}

Scenario LoadScenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot open scenario file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseScenario(ss.str(), path);
}

namespace {
void SetOnly(Scenario& s, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(fmt::format("--set {}: expected key=value", assignment));
  }
  const std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  Registry reg(s);
  const Key* k = reg.Find(key);
  if (!k) throw ConfigError(fmt::format("--set: unknown key {} = {}", key, value));
  // A bare word for a string key is taken as that string.
  if (k->type == "string" && (value.empty() || value.front() != '"')) value = "\"" + value + "\"";
  toml::table t;
  try {
    t = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    throw ConfigError(fmt::format("--set: {} = {}: not a valid {}", key, value, k->type));
  }
  try {
    k->set(*t.get("v"), key);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("--set: {}", e.what()));
  }
}
}  // namespace

void ApplySetting(Scenario& s, const std::string& assignment) {
  SetOnly(s, assignment);
  Finish(s);
}

void ApplySettings(Scenario& s, const std::vector<std::string>& assignments) {
  for (const auto& a : assignments) SetOnly(s, a);
  Finish(s);
}

sim::SimConfig RepetitionConfig(const Scenario& s, int index) {
  sim::SimConfig c = s.sim;
  const unsigned d = static_cast<unsigned>(index) * kRepetitionSeedStride;
  for (unsigned* seed : {&c.plant.sensor.seed, &c.field.tractor.seed, &c.field.gnss.gnss.seed,
                         &c.field.gnss.ins.seed, &c.field.load_seed}) {
    *seed += d;
  }
  return c;
}

std::vector<KeyInfo> ListKeys(Scenario& s) {
  Registry reg(s);
  std::vector<KeyInfo> out;
  for (const auto& k : reg.keys()) out.push_back({k.name, k.type, k.get()});
  return out;
}

}  // namespace ehsteer::experiments
