#pragma once
// Single-contact impact experiments for verification against closed forms (Chung & Ooi 2011):
// two equal spheres, or a sphere and a rigid-or-elastic plane, meeting at a given speed. Used by
// the tests and by `sandbridge verify`.

#include "dem/contact/contact_law.h"
#include "dem/core/vec3.h"

namespace sandbridge::dem {

struct ImpactSetup {
  bool against_wall = false;      ///< a sphere on the plane x = 0 instead of two spheres
  ContactParameters contact;      ///< law, friction, restitution, moduli
  double radius = 1.0e-3;         ///< m
  double density = 2650.0;        ///< kg/m^3
  double normal_speed = 0.2;      ///< m/s, approach speed (relative, for two spheres)
  double tangential_speed = 0.0;  ///< m/s, sphere-wall only
  double wall_stiffness = 0.0;    ///< N/m, linear law; 0 is rigid
  double wall_friction = 0.0;
  double time_step = 1.0e-8;  ///< s
};

struct ImpactMeasurement {
  double duration = 0.0;                   ///< s, between the zero crossings of the overlap
  double peak_overlap = 0.0;               ///< m
  double peak_force = 0.0;                 ///< N, normal force
  double normal_restitution = 0.0;         ///< separation over approach speed
  double tangential_velocity_ratio = 0.0;  ///< tangential speed after over before (wall)
  double spin_after = 0.0;                 ///< rad/s, magnitude (wall)
  double mass = 0.0;                       ///< kg, of one sphere
};

ImpactMeasurement run_impact(const ImpactSetup& setup);

}  // namespace sandbridge::dem
