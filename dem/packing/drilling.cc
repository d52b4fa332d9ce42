#include "dem/packing/drilling.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/contact/parallel_bond.h"
#include "dem/core/simulation.h"

namespace sandbridge::dem {

std::size_t bond_sample(Simulation& sim, const BondParameters& parameters, double bond_modulus,
                        double shear_normal_ratio, std::uint64_t seed) {
  if (!(bond_modulus >= 0.0))
    throw InputError("Bonding/bond modulus", format_number(bond_modulus), ">= 0 Pa");
  if (!(shear_normal_ratio >= 0.0))
    throw InputError("Bonding/shear to normal stiffness ratio", format_number(shear_normal_ratio),
                     ">= 0");
  BondParameters bp = parameters;
  const ParticleSystem& p = sim.particles();
  if (bond_modulus > 0.0) {
    // The stiffest bond joins the two smallest grains; creating every bond with it first lets
    // bond_contacts() fix a time step that is safe for all of them.
    double r_min = 1.0e300;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!p.is_removed(i))
        r_min = std::min(r_min, p.radius[i]);
    bp.normal_stiffness = bond_modulus / (2.0 * r_min);
    bp.shear_stiffness = shear_normal_ratio * bp.normal_stiffness;
  }
  BondSet& bonds = sim.bonds();
  const std::size_t first = bonds.size();
  const std::size_t created = sim.bond_contacts(bp, seed);
  if (bond_modulus > 0.0)
    for (std::size_t b = first; b < bonds.size(); ++b) {
      // PFC's parallel bond stiffness from its modulus: kn_bar = E_pb / (R_i + R_j).
      const double kn = bond_modulus / (p.radius[bonds.i[b]] + p.radius[bonds.j[b]]);
      bonds.properties[b].normal_stiffness = kn;
      bonds.properties[b].shear_stiffness = shear_normal_ratio * kn;
    }
  return created;
}

DrillResult drill_hole(Simulation& sim, const Vec3& axis_point, const Vec3& axis_in, double radius,
                       long ramp_steps) {
  if (!(radius > 0.0))
    throw InputError("Drilling/radius", format_number(radius), "> 0 m");
  if (ramp_steps < 0)
    throw InputError("Drilling/ramp steps", std::to_string(ramp_steps), ">= 0");
  const double axis_length = norm(axis_in);
  if (!(axis_length > 0.0))
    throw InputError("Drilling/axis", "zero vector", "a non-zero direction");
  const Vec3 axis = (1.0 / axis_length) * axis_in;
  ParticleSystem& p = sim.particles();
  std::vector<std::size_t> drilled;
  std::vector<char> in_hole(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.is_removed(i))
      continue;
    const Vec3 rel = p.position(i) - axis_point;
    if (norm2(rel - dot(rel, axis) * axis) < radius * radius) {
      drilled.push_back(i);
      in_hole[i] = 1;
    }
  }
  BondSet& bonds = sim.bonds();
  std::vector<std::size_t> hole_bonds;
  for (std::size_t b = 0; b < bonds.size(); ++b)
    if (!bonds.broken[b] && (in_hole[bonds.i[b]] || in_hole[bonds.j[b]]))
      hole_bonds.push_back(b);

  DrillResult out;
  out.ramp_steps = ramp_steps;
  if (ramp_steps > 0) {
    std::vector<double> k0(drilled.size());
    for (std::size_t k = 0; k < drilled.size(); ++k)
      k0[k] = p.stiffness[drilled[k]];
    std::vector<BondProperties> b0(hole_bonds.size());
    for (std::size_t k = 0; k < hole_bonds.size(); ++k)
      b0[k] = bonds.properties[hole_bonds[k]];
    for (long s = 1; s <= ramp_steps; ++s) {
      // Linear toward zero; the last factor 1 / (ramp_steps + 1) stays positive because a zero
      // stiffness means a rigid partner in series_stiffness (Eq. 4.9).
      const double factor = 1.0 - static_cast<double>(s) / static_cast<double>(ramp_steps + 1);
      const double previous =
          1.0 - static_cast<double>(s - 1) / static_cast<double>(ramp_steps + 1);
      for (std::size_t k = 0; k < drilled.size(); ++k)
        p.stiffness[drilled[k]] = factor * k0[k];
      for (std::size_t k = 0; k < hole_bonds.size(); ++k) {
        BondProperties& pr = bonds.properties[hole_bonds[k]];
        pr.normal_stiffness = factor * b0[k].normal_stiffness;
        pr.shear_stiffness = factor * b0[k].shear_stiffness;
        // The bond's elastic load is its stiffness times its deformation: it softens with it.
        BondState& st = bonds.state[hole_bonds[k]];
        const double scale = factor / previous;
        st.fn *= scale;
        st.fs = scale * st.fs;
        st.mn *= scale;
        st.ms = scale * st.ms;
      }
      sim.step(1);
    }
  }
  for (std::size_t i : drilled) {
    if (p.is_removed(i))
      continue;
    sim.remove_particle(i);
    ++out.n_removed;
    out.removed_mass += p.mass[i];
  }
  for (std::size_t b : hole_bonds)
    if (!bonds.broken[b]) {
      bonds.broken[b] = 1;  // taken out with the grain, not a failure: no break record
      ++out.n_bonds_removed;
    }
  sim.setup();  // the neighbour list forgets the removed grains
  return out;
}

}  // namespace sandbridge::dem
