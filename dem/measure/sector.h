#pragma once
// Measurement regions shaped as cylindrical sectors r1..r2, theta1..theta2, z1..z2 about the z
// axis through `origin`, matching a block of the SPF cylindrical grid (thesis Appendix A).
// Porosity from the volume each sphere shares with the sector: the sector is sliced at constant
// z, each slice of a sphere is a disc whose common area with the annular wedge is exact (Green's
// theorem over circular arcs), and the slices are summed by Gauss-Legendre quadrature in
// z = z_c + R sin(u), split where the slice's shape changes, so that no panel integrates a kink.

#include <cstddef>

#include "dem/core/vec3.h"
#include "dem/measure/measurement.h"

namespace sandbridge::dem {

class Simulation;

struct CylindricalSector {
  Vec3 origin{0, 0, 0};           ///< a point on the axis (the axis is parallel to z)
  double r_inner = 0.0;           ///< m, >= 0
  double r_outer = 1.0;           ///< m, > r_inner
  double theta_begin = 0.0;       ///< rad
  double theta_end = 2.0 * M_PI;  ///< rad, theta_begin < theta_end <= theta_begin + 2 pi
  double z_bottom = 0.0;          ///< m
  double z_top = 1.0;             ///< m, > z_bottom

  double volume() const;
  bool contains(const Vec3& x) const;
  /// Throws InputError for an empty or inverted sector.
  void check() const;
};

/// Area common to the disc (centre (cx, cy) relative to the axis, radius a) and the annular
/// wedge r_inner <= rho <= r_outer, theta_begin <= theta <= theta_end (exact).
double disc_sector_area(const CylindricalSector& sector, double cx, double cy, double a);

/// Volume common to a sphere and the sector (m^3); relative error below 1e-9 (tests).
double sphere_sector_volume(const CylindricalSector& sector, const Vec3& centre, double radius);

/// Porosity, particle count (centres inside), coordination, average stress (Eq. 4.24) and strain
/// rate (best-fit velocity gradient) of the sector. No periodic images.
Measurement measure(const Simulation& sim, const CylindricalSector& sector);

}  // namespace sandbridge::dem
