// Steering loads.
//
// HIL load system (docs/system.md 4.4): a double-rod load cylinder in series with the steering
// cylinder, its chambers joined through a proportional orifice valve of area Apv. With the
// incompressible model  Qp = cd Apv sqrt(2/rho (Pp1 - Pp2)),  Qp = Ap ydot:
//   Fp = rho Ap^3 / (2 cd^2) * (ydot / Apv)^2 * sign(ydot)  =  k ydot |ydot|.
// A scenario sets the orifice area, or the peak load it wants at a given peak piston speed, and
// the model finds the orifice: Apv = ydot_peak * sqrt(rho Ap^3 / (2 cd^2 F_peak)).
// The load cylinder's own seals add dry friction whenever it is fitted (every HIL test).
// Tractor load: king-pin and tyre resistance as a Coulomb force measured at the cylinder
// (656 N with the front axle raised, docs/system.md 4.4); it adds to the cylinder's seal friction.
#pragma once

namespace ehsteer::plant {

struct HilLoadParams {
  double cylinder_bore_m = 0.050;
  double cylinder_rod_m = 0.028;
  double discharge_coefficient = 0.7;
  double seal_static_friction_n = 300.0;   ///< load-cylinder seals, break-away
  double seal_coulomb_friction_n = 200.0;  ///< load-cylinder seals, sliding

  double PistonArea() const;
  void Validate() const;
};

/// k of F = k v |v| for an orifice area [m2]; 0 for a fully open (infinite) orifice.
double HilLoadCoefficient(const HilLoadParams& p, double density_kg_m3, double orifice_area_m2);
/// The orifice area that gives `peak_load_n` at `peak_speed_m_s`.
double HilOrificeForPeakLoad(const HilLoadParams& p, double density_kg_m3, double peak_load_n,
                             double peak_speed_m_s);

}  // namespace ehsteer::plant
