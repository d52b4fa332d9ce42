#pragma once
// Measurement regions (PFC's measurement spheres): porosity from exact sphere-sphere
// intersection volumes rather than centroid counts, coordination number and the average stress
// tensor of the particles whose centres lie inside (thesis Eq. 4.15-4.24).

#include <array>
#include <cstddef>

#include "dem/core/vec3.h"

namespace sandbridge::dem {

class Simulation;

/// Volume common to two spheres of radii r1, r2 whose centres are d apart (exact lens volume).
double sphere_intersection_volume(double r1, double r2, double d);

struct MeasurementSphere {
  Vec3 centre;
  double radius = 0.0;  ///< m
};

struct Measurement {
  double porosity = 0.0;        ///< 1 - (solid volume inside the sphere) / (sphere volume)
  std::size_t n_particles = 0;  ///< particles with their centre inside
  double coordination = 0.0;    ///< mean contacts per particle of those
  /// Average stress (Pa), compression positive, symmetric part, row-major xx xy xz yx ...:
  /// sigma = -(1 - n) / sum V_p * sum_p sum_c (x_c - x_p) (x) F_c (Eq. 4.24, PFC's form with the
  /// porosity correction).
  std::array<double, 9> stress{};
  double mean_stress() const { return (stress[0] + stress[4] + stress[8]) / 3.0; }
};

/// Measures a region of the current state (periodic images through the domain).
Measurement measure(const Simulation& sim, const MeasurementSphere& region);

}  // namespace sandbridge::dem
