#include "dem/contact/parallel_bond.h"

#include <algorithm>
#include <cstdio>

namespace sandbridge::dem {

void BondParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection("Parallel bond");
  s.declare_real("normal stiffness", 1.0e13, 0.0, 1.0e20, "Pa/m",
                 "Bond normal stiffness kn_bar: normal stress per unit normal displacement.");
  s.declare_real("shear stiffness", 1.0e13, 0.0, 1.0e20, "Pa/m",
                 "Bond shear stiffness ks_bar: shear stress per unit shear displacement.");
  s.declare_real("normal strength", 1.0e7, 0.0, 1.0e12, "Pa",
                 "Tensile strength sigma_c of the bond cement.");
  s.declare_real("shear strength", 1.0e7, 0.0, 1.0e12, "Pa",
                 "Shear strength tau_c of the bond cement.");
  s.declare_real("radius multiplier min", 1.0, 0.0, 10.0, "1",
                 "Smallest bond radius multiplier lambda; R_bar = lambda min(R_i, R_j).");
  s.declare_real("radius multiplier max", 1.0, 0.0, 10.0, "1",
                 "Largest bond radius multiplier; lambda is uniform in [min, max].");
  s.declare_real("degree of bonding", 1.0, 0.0, 1.0, "1",
                 "Fraction of the contacts that receive a bond.");
  s.declare_real("gap tolerance", 0.0, 0.0, 1.0, "m",
                 "Pairs whose surfaces are closer than this gap are bonded as if touching.");
  s.leave_subsection();
}

void BondParameters::parse_parameters(const ParameterValues& v_in) {
  ParameterValues v = v_in;
  v.enter_subsection("Parallel bond");
  normal_stiffness = v.get_real("normal stiffness");
  shear_stiffness = v.get_real("shear stiffness");
  normal_strength = v.get_real("normal strength");
  shear_strength = v.get_real("shear strength");
  radius_multiplier_min = v.get_real("radius multiplier min");
  radius_multiplier_max = v.get_real("radius multiplier max");
  degree_of_bonding = v.get_real("degree of bonding");
  gap_tolerance = v.get_real("gap tolerance");
  check();
}

void BondParameters::check() const {
  if (!(normal_stiffness > 0.0))
    throw InputError("Parallel bond/normal stiffness", dem::format_number(normal_stiffness),
                     "> 0 Pa/m");
  if (!(shear_stiffness >= 0.0))
    throw InputError("Parallel bond/shear stiffness", dem::format_number(shear_stiffness),
                     ">= 0 Pa/m");
  if (!(normal_strength > 0.0))
    throw InputError("Parallel bond/normal strength", dem::format_number(normal_strength),
                     "> 0 Pa");
  if (!(shear_strength > 0.0))
    throw InputError("Parallel bond/shear strength", dem::format_number(shear_strength), "> 0 Pa");
  if (!(radius_multiplier_min > 0.0))
    throw InputError("Parallel bond/radius multiplier min",
                     dem::format_number(radius_multiplier_min),
                     "> 0 (a bond of zero radius carries nothing)");
  if (!(radius_multiplier_max >= radius_multiplier_min))
    throw InputError("Parallel bond/radius multiplier max",
                     dem::format_number(radius_multiplier_max), ">= radius multiplier min");
  if (!(degree_of_bonding >= 0.0 && degree_of_bonding <= 1.0))
    throw InputError("Parallel bond/degree of bonding", dem::format_number(degree_of_bonding),
                     "in [0, 1]");
}

BondProperties BondParameters::properties(double ri, double rj, std::mt19937_64& rng) const {
  double lambda = radius_multiplier_min;
  if (radius_multiplier_max > radius_multiplier_min) {
    std::uniform_real_distribution<double> u(radius_multiplier_min, radius_multiplier_max);
    lambda = u(rng);
  }
  BondProperties b;
  b.normal_stiffness = normal_stiffness;
  b.shear_stiffness = shear_stiffness;
  b.radius = lambda * std::min(ri, rj);
  b.normal_strength = normal_strength;
  b.shear_strength = shear_strength;
  return b;
}

std::size_t BondSet::n_intact() const {
  return static_cast<std::size_t>(std::count(broken.begin(), broken.end(), 0));
}

void BondSet::reserve(std::size_t n) {
  i.reserve(n);
  j.reserve(n);
  properties.reserve(n);
  state.reserve(n);
  broken.reserve(n);
}

void BondSet::add(std::uint32_t a, std::uint32_t b, const BondProperties& p) {
  i.push_back(a);
  j.push_back(b);
  properties.push_back(p);
  state.push_back(BondState{});
  broken.push_back(0);
}

}  // namespace sandbridge::dem
