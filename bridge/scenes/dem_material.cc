#include "bridge/scenes/dem_material.h"

#include <deal.II/base/parameter_handler.h>

#include "bridge/input/dem_schema.h"
#include "dem/packing/drilling.h"

namespace sandbridge::bridge {

dem::ParameterSchema DemMaterial::schema() {
  dem::ParameterSchema schema;
  dem::ContactParameters::declare_parameters(schema);
  dem::IntegrationParameters::declare_parameters(schema);
  dem::NeighborList::declare_parameters(schema);
  dem::RadiusExpansionParameters::declare_parameters(schema);
  dem::BondParameters::declare_parameters(schema);
  return schema;
}

void DemMaterial::declare_parameters(dealii::ParameterHandler& prm) {
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  declare_schema(schema(), prm);
  prm.enter_subsection("Bonding");
  prm.declare_entry("bond modulus", "20e9", Double(0.0, 1e15),
                    "Parallel bond modulus E_pb: kn_bar = E_pb / (R_i + R_j) (Table 3.2: 20 GPa); "
                    "0 keeps the bond stiffnesses of the Parallel bond section. Units: Pa.");
  prm.declare_entry("shear to normal stiffness ratio", "0.2", Double(0.0, 100.0),
                    "ks_bar / kn_bar of the bonds (Table 3.2: 0.2). Units: 1.");
  prm.declare_entry("seed", "1", Integer(0, 2147483647), "Seed of the choice of bonded contacts.");
  prm.leave_subsection();
}

void DemMaterial::parse_parameters(const dealii::ParameterHandler& const_prm) {
  const dem::ParameterValues values = values_of_schema(schema(), const_prm);
  contact.parse_parameters(values);
  integration.parse_parameters(values);
  neighbors.parse_parameters(values);
  packing.parse_parameters(values);
  bond.parse_parameters(values);
  // The grains start at a fraction of their size while the packing grows them (Packing/initial
  // size fraction), and a fixed time step must already suit them then.
  dem::check_time_step_for_grains(integration, contact,
                                  packing.initial_size_fraction * packing.sizes.smallest_radius(),
                                  packing.density);
  auto& prm = const_cast<dealii::ParameterHandler&>(const_prm);  // getters are non-const
  prm.enter_subsection("Bonding");
  bond_modulus = prm.get_double("bond modulus");
  bond_shear_ratio = prm.get_double("shear to normal stiffness ratio");
  bond_seed = static_cast<std::uint64_t>(prm.get_integer("seed"));
  prm.leave_subsection();
}

void DemMaterial::apply_to(dem::Simulation& sim) const {
  sim.contact() = contact;
  sim.integration() = integration;
  sim.neighbors() = neighbors;
}

std::size_t DemMaterial::bond_sample(dem::Simulation& sim) const {
  return dem::bond_sample(sim, bond, bond_modulus, bond_shear_ratio, bond_seed);
}

}  // namespace sandbridge::bridge
