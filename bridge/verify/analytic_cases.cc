// Checks of the closed-form references themselves against independent closed forms, so that the
// numerical models are never compared with a wrong reference.

#include <cmath>

#include "bridge/analytic/risnes.h"
#include "bridge/scenes/wellbore_parameters.h"
#include "bridge/verify/verification.h"

namespace sandbridge::bridge {

namespace {

RisnesInput castlegate_table_3_1() {
  WellboreParameters defaults;  // thesis Table 3.1 and the TWC geometry of section 3.3
  return defaults.risnes_input();
}

std::vector<VerificationRow> risnes_against_duncan_fama() {
  // With the outer boundary far away and no flow, Risnes reduces to the ground-reaction
  // solution of a hole in an infinite Mohr-Coulomb medium.
  RisnesInput in = castlegate_table_3_1();
  in.outer_radius = 1000 * in.inner_radius;
  const double exact =
      duncan_fama_plastic_radius(in.inner_radius, in.outer_effective_radial_stress,
                                 in.inner_pressure, in.cohesion, in.friction_angle);
  const RisnesSolution far(in);
  return {relative_row("R_c, R_0 = 1000 R_i [m]", far.plastic_radius(), exact, 1e-4,
                       "Duncan-Fama ground reaction")};
}

std::vector<VerificationRow> risnes_thesis_plastic_thickness() {
  // Section 3.3: 60 MPa on the 8/80 mm cylinder, no flow: "2.6 mm for the maximum thickness of
  // the plastic zone". The thesis rounds to 0.1 mm, hence the 3 % tolerance.
  const RisnesSolution twc(castlegate_table_3_1());
  const double Ri = castlegate_table_3_1().inner_radius;
  return {relative_row("plastic thickness at 60 MPa [mm]", (twc.plastic_radius() - Ri) * 1e3, 2.6,
                       0.03, "thesis section 3.3 (Risnes, Table 3.1)")};
}

std::vector<VerificationRow> risnes_elastic_limit_is_lame() {
  // A rock too strong to yield, no fluid: the elastic zone formulas (Eq. 3.27-3.28) must give
  // Lame's thick-walled cylinder.
  RisnesInput in = castlegate_table_3_1();
  in.cohesion = 1e9;
  const RisnesSolution strong(in);
  std::vector<VerificationRow> rows;
  for (double r : {in.inner_radius, 2 * in.inner_radius, 0.5 * in.outer_radius}) {
    const double exact = lame_tangential_stress(in.inner_radius, in.outer_radius, in.inner_pressure,
                                                in.outer_effective_radial_stress, r);
    rows.push_back(relative_row("sigma_theta at r = " + std::to_string(r * 1e3) + " mm [Pa]",
                                strong.at(r).sigma_theta, exact, 1e-12, "Lame cylinder"));
  }
  return rows;
}

std::vector<VerificationRow> risnes_flow_rate() {
  // Uniform permeability: the flow rate is thesis Eq. 3.26 and the pressure is logarithmic.
  RisnesInput in = castlegate_table_3_1();
  in.outer_pressure = 10e6;
  const RisnesSolution flow(in);
  const double pi = 3.14159265358979323846;
  const double q = 2 * pi * in.permeability_elastic * in.height * in.outer_pressure /
                   (in.viscosity * std::log(in.outer_radius / in.inner_radius));
  const double r = 3 * in.inner_radius;
  const double p = in.outer_pressure * std::log(r / in.inner_radius) /
                   std::log(in.outer_radius / in.inner_radius);
  return {relative_row("flow rate, P_0 = 10 MPa [m^3/s]", flow.flow_rate(), q, 1e-12,
                       "thesis Eq. 3.26"),
          relative_row("pressure at r = 3 R_i [Pa]", flow.at(r).pressure, p, 1e-12,
                       "steady radial Darcy")};
}

}  // namespace

std::vector<VerificationCase> analytic_verification_cases() {
  return {
      {"risnes-duncan-fama", "Risnes (1982) plastic radius against Duncan-Fama, far boundary",
       risnes_against_duncan_fama},
      {"risnes-thesis", "Risnes plastic thickness on the thesis cylinder (2.6 mm at 60 MPa)",
       risnes_thesis_plastic_thickness},
      {"risnes-lame", "Risnes elastic zone against Lame when the rock does not yield",
       risnes_elastic_limit_is_lame},
      {"risnes-flow", "Risnes radial flow: Eq. 3.26 rate and logarithmic pressure",
       risnes_flow_rate},
  };
}

}  // namespace sandbridge::bridge
