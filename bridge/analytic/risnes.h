#pragma once
// Elastic-plastic stresses around a wellbore with radial flow: Risnes, Bratli & Horsrud (1982),
// thesis Eq. 3.24-3.28. Axisymmetric, plane strain, Mohr-Coulomb on effective stress
// (sigma' = sigma - p), compression positive. The reference every wellbore scene is checked
// against: pure FEM, pure DEM (twc-risnes) and hybrid.

namespace sandbridge::bridge {

struct RisnesInput {
  double inner_radius = 0.008;                  ///< R_i [m]
  double outer_radius = 0.080;                  ///< R_0 [m]
  double height = 0.015;                        ///< h [m], for the flow rate
  double cohesion = 4.3e6;                      ///< c [Pa]
  double friction_angle = 0.0;                  ///< phi [rad]
  double poisson_ratio = 0.2;                   ///< nu [-]
  double beta = 1.0;                            ///< 1 - C_r/C_b [-]
  double permeability_elastic = 0.0;            ///< k_e [m^2]
  double permeability_plastic = 0.0;            ///< k_c [m^2]
  double viscosity = 1e-3;                      ///< mu [Pa s]
  double outer_effective_radial_stress = 60e6;  ///< sigma'_r at R_0 [Pa]
  double outer_pressure = 0.0;                  ///< P_0 [Pa]
  double inner_pressure = 0.0;                  ///< P_i [Pa], also the total radial stress at R_i
};

struct RisnesPoint {
  double sigma_r = 0.0;      ///< total radial stress [Pa]
  double sigma_theta = 0.0;  ///< total tangential stress [Pa]
  double pressure = 0.0;     ///< pore pressure [Pa]
  bool plastic = false;
};

class RisnesSolution {
 public:
  /// Solves for the plastic radius; throws std::invalid_argument for an impossible input.
  explicit RisnesSolution(const RisnesInput& input);

  /// R_c: where the elastic solution just meets the yield condition; R_i when the wall does not
  /// yield. Equal to R_0 (and fully_plastic() true) when the whole cylinder yields.
  double plastic_radius() const { return plastic_radius_; }
  bool fully_plastic() const { return fully_plastic_; }
  /// Volume flow rate into the well [m^3/s]; Eq. 3.26 for k_e = k_c, the series form otherwise.
  double flow_rate() const { return flow_rate_; }
  RisnesPoint at(double r) const;

  /// tan^2(alpha) with alpha = pi/4 + phi/2: the slope of the Mohr-Coulomb line.
  double passive_coefficient() const;

 private:
  /// Yield function of the elastic zone at its inner edge, for a trial plastic radius.
  double yield_at_boundary(double trial_radius) const;
  void set_state(double plastic_radius);
  RisnesPoint plastic_at(double r) const;
  RisnesPoint elastic_at(double r) const;

  RisnesInput in_;
  double plastic_radius_ = 0.0;
  bool fully_plastic_ = false;
  double flow_rate_ = 0.0;
  double pressure_at_boundary_ = 0.0;  ///< P_c
  double sigma_r_at_boundary_ = 0.0;   ///< sigma_rc (total)
};

/// Plastic radius of a hole in an infinite Mohr-Coulomb medium without flow (Duncan-Fama):
/// R_c = R_w [2(sigma (q-1) + C0) / ((1+q)((q-1) p_w + C0))]^(1/(q-1)).
double duncan_fama_plastic_radius(double well_radius, double far_field_stress, double well_pressure,
                                  double cohesion, double friction_angle);

/// Lame thick-walled cylinder, tangential stress at radius r (compression positive).
double lame_tangential_stress(double inner_radius, double outer_radius, double inner_pressure,
                              double outer_pressure, double r);

}  // namespace sandbridge::bridge
