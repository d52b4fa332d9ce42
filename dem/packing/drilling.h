#pragma once
// Finishing a sample: parallel bonds at a degree of bonding with their stiffness from a bond
// modulus, and drilling a hole (thesis section 3.4.1: the grain stiffness inside the borehole
// is decreased gradually to zero, then the grains are removed).

#include <cstddef>
#include <cstdint>

#include "dem/core/vec3.h"

namespace sandbridge::dem {

class Simulation;
class BondParameters;

/// Bonds the contacts of the sample with probability parameters.degree_of_bonding and, when
/// bond_modulus > 0, gives each bond PFC's stiffness kn_bar = E_pb / (R_i + R_j) (Pa/m) and
/// ks_bar = shear_normal_ratio kn_bar. Returns the number of bonds created.
std::size_t bond_sample(Simulation& sim, const BondParameters& parameters, double bond_modulus,
                        double shear_normal_ratio, std::uint64_t seed);

struct DrillResult {
  std::size_t n_removed = 0;
  double removed_mass = 0.0;        ///< kg
  std::size_t n_bonds_removed = 0;  ///< bonds to removed grains (not counted as failures)
  long ramp_steps = 0;
};

/// Removes the grains whose centre lies within `radius` of the axis through `axis_point` along
/// `axis`. With ramp_steps > 0 their normal stiffness and the stiffness and load of their bonds
/// are first lowered linearly toward zero over that many steps while the model cycles.
DrillResult drill_hole(Simulation& sim, const Vec3& axis_point, const Vec3& axis, double radius,
                       long ramp_steps);

}  // namespace sandbridge::dem
