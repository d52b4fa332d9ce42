#pragma once
// The DEM material of a case: contact law, integration, neighbour list, packing (radius
// expansion), parallel bonds and their stiffness from a bond modulus. One declaration shared by
// `sandbridge calibrate` and the sanding scenes, so that a calibrated material is pasted into a
// sanding case unchanged.

#include <cstdint>

#include "dem/contact/contact_law.h"
#include "dem/contact/parallel_bond.h"
#include "dem/core/parameters.h"
#include "dem/core/simulation.h"
#include "dem/neighbor/neighbor_list.h"
#include "dem/packing/radius_expansion.h"

namespace dealii {
class ParameterHandler;
}

namespace sandbridge::bridge {

struct DemMaterial {
  /// Contact law, Integration, Neighbor list, Packing and Bonds subsections.
  static dem::ParameterSchema schema();
  /// The schema plus the "Bonding" subsection (bond modulus, stiffness ratio, seed).
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);

  /// Gives the simulation this material's contact, integration and neighbour parameters.
  void apply_to(dem::Simulation& sim) const;
  /// Bonds the sample's contacts (degree of bonding, radius multiplier and strengths from
  /// `bond`, stiffness from the bond modulus); returns the number of bonds.
  std::size_t bond_sample(dem::Simulation& sim) const;

  dem::ContactParameters contact;
  dem::IntegrationParameters integration;
  dem::NeighborList neighbors;
  dem::RadiusExpansionParameters packing;
  dem::BondParameters bond;
  double bond_modulus = 0.0;      ///< Pa; 0 keeps the stiffnesses of `bond`
  double bond_shear_ratio = 0.2;  ///< ks_bar / kn_bar
  std::uint64_t bond_seed = 1;
};

}  // namespace sandbridge::bridge
