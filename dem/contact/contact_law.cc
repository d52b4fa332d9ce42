#include "dem/contact/contact_law.h"

#include <cstdio>

namespace sandbridge::dem {

const std::vector<ContactLawEntry>& contact_law_table() {
  static const std::vector<ContactLawEntry> table = {
      {"linear", ContactLaw::linear,
       "linear springs k = 4 R E_c per particle in series, ks = ratio kn, Coulomb slip, "
       "optional dashpots",
       "Itasca PFC3D (2008); Cui thesis Eq. 3.1-3.3, 4.9, 4.31"},
      {"hertz_mindlin", ContactLaw::hertz_mindlin,
       "Hertz normal force, Mindlin no-slip tangential stiffness, Coulomb slip, optional "
       "dashpots",
       "Hertz (1882); Mindlin (1949); Tsuji et al. (1992) damping"},
  };
  return table;
}

const ContactLawEntry& contact_law_by_name(const std::string& name) {
  std::string names;
  for (const auto& e : contact_law_table()) {
    if (e.name == name)
      return e;
    names += (names.empty() ? "" : ", ") + e.name;
  }
  throw InputError("Contact/law", name, "one of " + names);
}

void ContactParameters::declare_rig_subset(ParameterSchema& s) {
  s.enter_subsection("Contact");
  s.declare_real("friction", 0.5, 0.0, 10.0, "1", "Coulomb friction coefficient at contacts.");
  s.declare_selection(
      "pair loop", "vector", {"scalar", "vector"},
      "How the linear law's particle contacts are computed: eight neighbour-list entries at a "
      "time in AVX-512 lanes, parallel bonds included (vector, the default; about 1.5 times "
      "as fast as scalar at 20,000 and 100,000 particles), or one at a time (scalar). The two "
      "agree within round-off; a sample near failure "
      "amplifies that into another realization, as another seed or thread count would. "
      "Hertz-Mindlin contacts, rolling resistance, water elements and energy book-keeping take "
      "the scalar loop either way, and so does a build without AVX-512.");
  s.leave_subsection();
}

double ContactParameters::parse_friction(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection("Contact");
  const double friction = v.get_real("friction");
  if (!(friction >= 0.0))
    throw InputError("Contact/friction", dem::format_number(friction), ">= 0");
  return friction;
}

bool ContactParameters::parse_pair_loop(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection("Contact");
  return v.get_text("pair loop") == "vector";
}

void ContactParameters::declare_parameters(ParameterSchema& s) {
  declare_rig_subset(s);
  s.enter_subsection("Contact");
  std::vector<std::string> names;
  for (const auto& e : contact_law_table())
    names.push_back(e.name);
  s.declare_selection("law", "linear", names,
                      "Particle-particle contact law, chosen from the table of contact laws.");
  s.declare_real("shear to normal stiffness ratio", 1.0, 0.0, 10.0, "1",
                 "Ratio ks/kn of the linear law's tangential to normal stiffness.");
  s.declare_real("restitution", 1.0, 0.0, 1.0, "1",
                 "Normal coefficient of restitution given by the viscous dashpots; 1 means no "
                 "dashpots.");
  s.declare_real("contact modulus", 1.0e8, 0.0, 1.0e15, "Pa",
                 "Contact modulus E_c of the linear law: each particle has k = 4 R E_c "
                 "(thesis Eq. 4.31).");
  s.declare_real("young modulus", 7.0e10, 0.0, 1.0e15, "Pa",
                 "Grain Young's modulus of the Hertz-Mindlin law.");
  s.declare_real("poisson ratio", 0.25, -1.0, 0.5, "1",
                 "Grain Poisson's ratio of the Hertz-Mindlin law.");
  s.declare_selection("rolling resistance", "none", {"none", "elastic-plastic"},
                      "Rolling resistance at particle and wall contacts: none, or the "
                      "elastic-plastic spring-dashpot model (Ai et al. 2011, type C) with "
                      "k_r = 2.25 k_n mu_r^2 R_r^2 and the limit moment mu_r R_r F_n.");
  s.declare_real("rolling friction", 0.0, 0.0, 10.0, "1",
                 "Coefficient of rolling resistance mu_r: the rolling moment is at most "
                 "mu_r R_r F_n, R_r = R_i R_j / (R_i + R_j).");
  s.declare_real("rolling damping", 0.0, 0.0, 10.0, "1",
                 "Viscous rolling damping as a fraction of its critical value "
                 "2 sqrt(I_r k_r), acting while the rolling spring is elastic.");
  s.leave_subsection();
}

void ContactParameters::parse_parameters(const ParameterValues& v_in) {
  ParameterValues v = v_in;
  v.enter_subsection("Contact");
  const auto& entry = contact_law_by_name(v.get_text("law"));
  law = entry.law;
  law_name = entry.name;
  friction = parse_friction(v_in);
  shear_normal_ratio = v.get_real("shear to normal stiffness ratio");
  restitution = v.get_real("restitution");
  contact_modulus = v.get_real("contact modulus");
  young_modulus = v.get_real("young modulus");
  poisson_ratio = v.get_real("poisson ratio");
  rolling_resistance = v.get_text("rolling resistance") == "elastic-plastic";
  rolling_friction = v.get_real("rolling friction");
  rolling_damping = v.get_real("rolling damping");
  vector_pair_loop = parse_pair_loop(v_in);
  check();
}

void ContactParameters::check() const {
  if (!(friction >= 0.0))
    throw InputError("Contact/friction", dem::format_number(friction), ">= 0");
  if (!(shear_normal_ratio >= 0.0))
    throw InputError("Contact/shear to normal stiffness ratio",
                     dem::format_number(shear_normal_ratio), ">= 0");
  if (!(restitution > 0.0 && restitution <= 1.0))
    throw InputError("Contact/restitution", dem::format_number(restitution), "0 < e <= 1");
  if (law == ContactLaw::linear && !(contact_modulus > 0.0))
    throw InputError("Contact/contact modulus", dem::format_number(contact_modulus), "> 0 Pa");
  if (rolling_resistance && !(rolling_friction > 0.0))
    throw InputError("Contact/rolling friction", dem::format_number(rolling_friction),
                     "> 0 when Contact/rolling resistance is elastic-plastic");
  if (!(rolling_damping >= 0.0))
    throw InputError("Contact/rolling damping", dem::format_number(rolling_damping), ">= 0");
  if (law == ContactLaw::hertz_mindlin) {
    if (!(young_modulus > 0.0))
      throw InputError("Contact/young modulus", dem::format_number(young_modulus), "> 0 Pa");
    if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
      throw InputError("Contact/poisson ratio", dem::format_number(poisson_ratio), "-1 < nu < 0.5");
  }
}

}  // namespace sandbridge::dem
