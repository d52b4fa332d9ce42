#pragma once
// The regular (simple cubic, "loose") packing of thesis section 4.3.1 and 4.3.3.1: equal spheres
// on a cubic lattice of spacing 2R, touching, in a box of six plane walls that touch them.

#include <cstddef>

#include "dem/core/vec3.h"

namespace sandbridge::dem {
class Simulation;
}

namespace sandbridge::dem::sdp {

struct CubicLattice {
  int nx = 8, ny = 8, nz = 8;  ///< spheres along each axis
  double radius = 0.5e-3;      ///< m
  double density = 2650.0;     ///< kg/m^3
  Vec3 upper() const { return {2 * radius * nx, 2 * radius * ny, 2 * radius * nz}; }
};

/// Adds the spheres (lower corner of the box at the origin) and the six walls (add_box_walls);
/// returns the index of the first wall.
std::size_t add_cubic_lattice_in_box(Simulation& sim, const CubicLattice& lattice,
                                     double wall_stiffness, double wall_friction);

}  // namespace sandbridge::dem::sdp
