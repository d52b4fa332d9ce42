#pragma once
// The controls of every stage that cycles a sample towards static equilibrium under servo walls:
// consolidation, seating, the equilibrium after a load increment or after drilling. One
// "Equilibrium" subsection for all scenes, so that a tolerance in a case file means the same
// whichever rig reads it.

#include "dem/core/parameters.h"

namespace sandbridge::dem {

struct EquilibriumParameters {
  /// Subsection "Equilibrium".
  static void declare_parameters(ParameterSchema& schema);
  void parse_parameters(const ParameterValues& values);
  /// Throws InputError for controls no stage could ever meet.
  void check() const;

  /// Mean unbalanced over mean contact force at which a stage is done (1 % as the thesis).
  double unbalanced_force_tolerance = 0.01;
  /// Relative distance of every servo wall stress from its target at which a stage is done.
  double stress_tolerance = 0.01;
  long max_steps = 200000;          ///< DEM steps allowed per stage
  double servo_max_velocity = 1.0;  ///< m/s, largest speed the servo gives a wall
};

}  // namespace sandbridge::dem
