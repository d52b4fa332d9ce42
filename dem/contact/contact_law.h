#pragma once
// The contact laws, chosen by name from one explicit table (contact_law_table()). The engine
// dispatches on the law once per step, outside the contact loop, to a loop templated on it; the
// per-contact physics is in contact/kernels.h.

#include <string>
#include <vector>

#include "dem/core/parameters.h"

namespace sandbridge::dem {

enum class ContactLaw { linear, hertz_mindlin };

struct ContactLawEntry {
  std::string name;
  ContactLaw law;
  std::string description;
  std::string reference;
};

/// Every contact law, by the name used in case files.
const std::vector<ContactLawEntry>& contact_law_table();
/// The entry named `name`; throws InputError listing the names when there is none.
const ContactLawEntry& contact_law_by_name(const std::string& name);

/// Particle-particle contact parameters shared by all particles.
class ContactParameters {
 public:
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);
  /// Throws InputError for physically impossible values.
  void check() const;
  /// Contact/friction and Contact/pair loop alone, for the rigs that take their test friction
  /// and loop from them but set the rest of the contact model themselves (the SDP rigs);
  /// declare_parameters declares them too.
  static void declare_rig_subset(ParameterSchema& schema);
  static double parse_friction(const ParameterValues& values);
  static bool parse_pair_loop(const ParameterValues& values);

  ContactLaw law = ContactLaw::linear;
  std::string law_name = "linear";
  double friction = 0.5;            ///< Coulomb coefficient (1)
  double shear_normal_ratio = 1.0;  ///< ks / kn of the linear law (1)
  double restitution = 1.0;         ///< normal coefficient of restitution from dashpots (1)
  double contact_modulus = 1.0e8;   ///< E_c of the linear law, k = 4 R E_c (Pa)
  double young_modulus = 7.0e10;    ///< grain Young's modulus of Hertz-Mindlin (Pa)
  double poisson_ratio = 0.25;      ///< grain Poisson's ratio of Hertz-Mindlin (1)
  /// Rolling resistance (contact/rolling_resistance.h), off by default.
  bool rolling_resistance = false;
  double rolling_friction = 0.0;  ///< mu_r: limit moment mu_r R_r F_n (1)
  double rolling_damping = 0.0;   ///< eta_r: fraction of the critical rolling damping (1)
  /// The linear law's contacts eight at a time (contact/linear_pair_batch.h) where the build
  /// and the case allow it (the default); the scalar loop otherwise.
  bool vector_pair_loop = true;
};

}  // namespace sandbridge::dem
