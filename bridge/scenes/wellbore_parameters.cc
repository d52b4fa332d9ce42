#include "bridge/scenes/wellbore_parameters.h"

#include <deal.II/base/parameter_handler.h>

#include <cmath>

#include "bridge/input/dem_schema.h"
#include "bridge/input/input_checks.h"
#include "fem/parameters.h"

namespace sandbridge::bridge {

using dealii::ParameterHandler;
using dealii::Patterns::Double;

namespace {
constexpr double pi = 3.14159265358979323846;

dem::ParameterSchema fluid_schema() {
  dem::ParameterSchema schema;
  dem::FluidParameters::declare_parameters(schema);
  return schema;
}
}  // namespace

void WellboreParameters::declare_parameters(ParameterHandler& prm) {
  prm.enter_subsection("Wellbore geometry");
  prm.declare_entry("Inner radius", "0.008", Double(0), "Radius of the well, R_i. Units: m.");
  prm.declare_entry("Outer radius", "0.08", Double(0),
                    "Radius of the outer boundary where the far-field stress and pressure act, "
                    "R_0. Units: m.");
  prm.declare_entry("Height", "0.015", Double(0),
                    "Thickness of the slab between the platens, h. Units: m.");
  prm.leave_subsection();

  prm.enter_subsection("Rock");
  prm.declare_entry("Young modulus", "6e9", Double(0),
                    "Drained Young's modulus of the rock. Units: Pa.");
  prm.declare_entry("Poisson ratio", "0.2", Double(-1, 0.5),
                    "Drained Poisson's ratio, at most 0.49 (the FEM locks toward 0.5). Units: 1.");
  prm.declare_entry("Cohesion", "4.3e6", Double(0), "Mohr-Coulomb cohesion c. Units: Pa.");
  prm.declare_entry("Friction angle", "46.5", Double(0, 90),
                    "Mohr-Coulomb internal friction angle phi. Units: degrees.");
  prm.declare_entry("Beta", "1", Double(0, 1),
                    "Rock compressibility coefficient beta = 1 - C_r/C_b (Risnes 1982). Units: 1.");
  prm.declare_entry("Porosity", "0.25", Double(0, 1), "Initial porosity, in (0, 1). Units: 1.");
  prm.declare_entry("Elastic zone permeability", "5.9215398e-13", Double(0),
                    "Permeability k_e of the intact rock (Table 3.1: 0.6 D = 5.9215398e-13 m^2). "
                    "Units: m^2.");
  prm.declare_entry("Plastic zone permeability", "5.9215398e-13", Double(0),
                    "Permeability k_c of the yielded rock around the well (1 D = 9.869233e-13 "
                    "m^2). Units: m^2.");
  prm.leave_subsection();

  declare_schema(fluid_schema(), prm);

  prm.enter_subsection("Loading");
  prm.declare_entry(
      "Sigma H", "60e6", Double(0),
      "Maximum horizontal effective stress applied at the outer boundary. Units: Pa.");
  prm.declare_entry(
      "Sigma h", "60e6", Double(0),
      "Minimum horizontal effective stress applied at the outer boundary. Units: Pa.");
  prm.declare_entry("Outer pressure", "0", Double(0),
                    "Pore pressure at the outer boundary, P_0. Units: Pa.");
  prm.declare_entry(
      "Well pressure", "0", Double(0),
      "Fluid pressure in the well, P_i; also the radial stress on the wall. Units: Pa.");
  prm.leave_subsection();
}

void WellboreParameters::parse_parameters(const ParameterHandler& const_prm) {
  auto& prm = const_cast<ParameterHandler&>(const_prm);  // getters are non-const in deal.II
  prm.enter_subsection("Wellbore geometry");
  geometry.inner_radius = prm.get_double("Inner radius");
  geometry.outer_radius = prm.get_double("Outer radius");
  geometry.height = prm.get_double("Height");
  prm.leave_subsection();
  require_input(geometry.inner_radius > 0, "Wellbore geometry/Inner radius", geometry.inner_radius,
                "a radius > 0");
  require_input(geometry.outer_radius > geometry.inner_radius, "Wellbore geometry/Outer radius",
                geometry.outer_radius, "a radius larger than the inner radius");
  require_input(geometry.height > 0, "Wellbore geometry/Height", geometry.height, "a height > 0");

  prm.enter_subsection("Rock");
  rock.young_modulus = prm.get_double("Young modulus");
  rock.poisson_ratio = prm.get_double("Poisson ratio");
  rock.cohesion = prm.get_double("Cohesion");
  rock.friction_angle = prm.get_double("Friction angle");
  rock.beta = prm.get_double("Beta");
  rock.porosity = prm.get_double("Porosity");
  rock.permeability_elastic = prm.get_double("Elastic zone permeability");
  rock.permeability_plastic = prm.get_double("Plastic zone permeability");
  prm.leave_subsection();
  require_input(rock.young_modulus > 0, "Rock/Young modulus", rock.young_modulus, "E > 0");
  require_input(rock.poisson_ratio <= fem::kMaxDrainedPoissonRatio, "Rock/Poisson ratio",
                rock.poisson_ratio,
                "-1 < nu <= 0.49 (the FEM's displacement formulation locks as nu approaches 0.5: "
                "3.4 % error at 0.49, 34 % at 0.499)");
  require_input(rock.friction_angle > 0 && rock.friction_angle < 90, "Rock/Friction angle",
                rock.friction_angle, "0 < phi < 90 degrees");
  require_input(rock.porosity > 0 && rock.porosity < 1, "Rock/Porosity", rock.porosity,
                "0 < porosity < 1");
  require_input(rock.permeability_elastic > 0, "Rock/Elastic zone permeability",
                rock.permeability_elastic, "k > 0 m^2");
  require_input(rock.permeability_plastic > 0, "Rock/Plastic zone permeability",
                rock.permeability_plastic, "k > 0 m^2");

  fluid.parse_parameters(values_of_schema(fluid_schema(), prm));

  prm.enter_subsection("Loading");
  loading.sigma_H = prm.get_double("Sigma H");
  loading.sigma_h = prm.get_double("Sigma h");
  loading.outer_pressure = prm.get_double("Outer pressure");
  loading.well_pressure = prm.get_double("Well pressure");
  prm.leave_subsection();
  require_input(loading.sigma_H >= loading.sigma_h, "Loading/Sigma H", loading.sigma_H,
                "Sigma H >= Sigma h (the maximum horizontal stress)");
}

RisnesInput WellboreParameters::risnes_input() const {
  RisnesInput in;
  in.inner_radius = geometry.inner_radius;
  in.outer_radius = geometry.outer_radius;
  in.height = geometry.height;
  in.cohesion = rock.cohesion;
  in.friction_angle = rock.friction_angle * pi / 180;
  in.poisson_ratio = rock.poisson_ratio;
  in.beta = rock.beta;
  in.permeability_elastic = rock.permeability_elastic;
  in.permeability_plastic = rock.permeability_plastic;
  in.viscosity = fluid.viscosity;
  in.outer_effective_radial_stress = loading.sigma_h;
  in.outer_pressure = loading.outer_pressure;
  in.inner_pressure = loading.well_pressure;
  return in;
}

}  // namespace sandbridge::bridge
