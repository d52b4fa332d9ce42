#pragma once
// The physical inputs every wellbore scene shares, so that pure-FEM, pure-DEM and hybrid runs of
// one scene read the same rock, fluid, geometry and loading. Defaults: thesis Table 3.1
// (Castlegate sandstone, thick-walled cylinder 8/80 mm, 15 mm high).

#include "bridge/analytic/risnes.h"
#include "dem/core/fluid.h"

namespace dealii {
class ParameterHandler;
}

namespace sandbridge::bridge {

struct WellboreGeometry {
  double inner_radius = 0.008;  ///< well radius R_i [m]
  double outer_radius = 0.080;  ///< outer boundary R_0 [m]
  double height = 0.015;        ///< slab thickness h [m]
};

struct RockProperties {
  double young_modulus = 6e9;                        ///< drained E [Pa]
  double poisson_ratio = 0.2;                        ///< drained nu [-]
  double cohesion = 4.3e6;                           ///< c [Pa]
  double friction_angle = 46.5;                      ///< phi [degrees]
  double beta = 1.0;                                 ///< 1 - C_r/C_b [-]
  double porosity = 0.25;                            ///< [-]
  double permeability_elastic = 0.6 * 9.869233e-13;  ///< k_e [m^2] (0.6 D)
  double permeability_plastic = 0.6 * 9.869233e-13;  ///< k_c [m^2] (0.6 D)
};

struct WellboreLoading {
  double sigma_H = 60e6;        ///< maximum horizontal effective stress at R_0 [Pa]
  double sigma_h = 60e6;        ///< minimum horizontal effective stress at R_0 [Pa]
  double outer_pressure = 0.0;  ///< pore pressure at R_0 [Pa]
  double well_pressure = 0.0;   ///< pressure in the well [Pa]
};

struct WellboreParameters {
  WellboreGeometry geometry;
  RockProperties rock;
  dem::FluidParameters fluid;  ///< "Fluid", the one declaration every model reads
  WellboreLoading loading;

  /// Subsections "Wellbore geometry", "Rock", "Fluid", "Loading".
  static void declare_parameters(dealii::ParameterHandler& prm);
  /// Reads and checks; throws InputError for a physically impossible value.
  void parse_parameters(const dealii::ParameterHandler& prm);

  /// The axisymmetric Risnes input (isotropic loading: uses sigma_h; the caller checks isotropy).
  RisnesInput risnes_input() const;
};

}  // namespace sandbridge::bridge
