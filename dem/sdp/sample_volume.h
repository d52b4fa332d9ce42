#pragma once
// Volumes of a sample in a box of six plane walls (thesis Eq. 4.68-4.74): the box from the wall
// positions, the solid as the spheres less their particle-particle lenses and particle-wall caps,
// and the pores as the rest. The pore volume change gives the pore pressure of Eq. 4.58-4.59
// independently of the water elements.

#include <cstddef>
#include <vector>

#include "dem/packing/radius_expansion.h"

namespace sandbridge::dem {
class Simulation;
}

namespace sandbridge::dem::sdp {

struct SampleVolumes {
  double total = 0.0;  ///< m^3, Eq. 4.68
  double solid = 0.0;  ///< m^3, Eq. 4.69-4.74
  double voids() const { return total - solid; }
  double porosity() const { return voids() / total; }
};

/// Walls first_wall .. first_wall + 5 as add_box_walls() makes them (x-, x+, y-, y+, z-, z+).
SampleVolumes box_sample_volumes(const Simulation& sim, std::size_t first_wall);
/// The same inside the walls of a vessel (a cylinder between platens: V = pi R^2 h, Eq. 4.68;
/// a grain cut by the curved wall loses the cap of Eq. 4.73 for a plane, first order in r/R).
SampleVolumes vessel_sample_volumes(const Simulation& sim, const VesselWalls& walls);

/// Pore pressure implied by the pore volume change from `before` to `after` with water of
/// compressibility C_w: the linear form of Eq. 4.58-4.59 and the exact K_f ln(V_p0 / V_p).
struct VoidChangePressure {
  double linear = 0.0;  ///< Pa
  double exact = 0.0;   ///< Pa
};
VoidChangePressure pore_pressure_from_volumes(const SampleVolumes& before,
                                              const SampleVolumes& after,
                                              double water_compressibility);

}  // namespace sandbridge::dem::sdp
