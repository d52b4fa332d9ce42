#include "dem/packing/equilibrium_parameters.h"

#include <string>

namespace sandbridge::dem {

namespace {
const char* const kSection = "Equilibrium";
}  // namespace

void EquilibriumParameters::declare_parameters(ParameterSchema& s) {
  s.enter_subsection(kSection);
  s.declare_real("unbalanced force tolerance", 0.01, 0.0, 1.0, "1",
                 "Mean unbalanced force over mean contact force at which an equilibrium stage "
                 "is done (1 % as the thesis). The oedometer and undrained-compression rigs seat "
                 "an irregular sample to at least 1 % whatever this says; the packing's own "
                 "equilibrium after the radius expansion takes Packing/unbalanced force "
                 "tolerance (sdp-triaxial-undrained: this one).");
  s.declare_real("stress tolerance", 0.01, 0.0, 1.0, "1",
                 "Relative distance of every servo wall stress from its target at which an "
                 "equilibrium stage is done (the oedometer and undrained-compression rigs seat "
                 "an irregular sample to at least 1 %).");
  s.declare_integer("max steps", 200000, 1, 1000000000,
                    "DEM steps allowed for each equilibrium stage (each consolidation, seating, "
                    "load increment, confinement or the equilibrium after drilling); a stage "
                    "that runs out is reported as not converged. The packing's own equilibrium "
                    "after the radius expansion takes Packing/max equilibrium steps "
                    "(sdp-triaxial-undrained: this one).");
  s.declare_real("servo max velocity", 1.0, 0.0, 1.0e3, "m/s",
                 "Largest speed the servo may give a wall (the oedometer and "
                 "undrained-compression rigs keep the walls' own 1 m/s).");
  s.leave_subsection();
}

void EquilibriumParameters::parse_parameters(const ParameterValues& given) {
  ParameterValues v = given;
  v.enter_subsection(kSection);
  unbalanced_force_tolerance = v.get_real("unbalanced force tolerance");
  stress_tolerance = v.get_real("stress tolerance");
  max_steps = v.get_integer("max steps");
  servo_max_velocity = v.get_real("servo max velocity");
  check();
}

void EquilibriumParameters::check() const {
  const std::string section = std::string(kSection) + "/";
  // A zero tolerance or a servo that cannot move would let every stage run to its step limit.
  if (!(unbalanced_force_tolerance > 0.0 && unbalanced_force_tolerance <= 1.0))
    throw InputError(section + "unbalanced force tolerance",
                     format_number(unbalanced_force_tolerance), "0 < tolerance <= 1");
  if (!(stress_tolerance > 0.0 && stress_tolerance <= 1.0))
    throw InputError(section + "stress tolerance", format_number(stress_tolerance),
                     "0 < tolerance <= 1");
  if (max_steps < 1)
    throw InputError(section + "max steps", std::to_string(max_steps), ">= 1");
  if (!(servo_max_velocity > 0.0))
    throw InputError(section + "servo max velocity", format_number(servo_max_velocity), "> 0 m/s");
}

}  // namespace sandbridge::dem
