#include "dem/sdp/cubic_lattice.h"

#include <string>

#include "dem/core/simulation.h"
#include "dem/packing/box_sample.h"

namespace sandbridge::dem::sdp {

std::size_t add_cubic_lattice_in_box(Simulation& sim, const CubicLattice& q, double wall_stiffness,
                                     double wall_friction) {
  if (q.nx < 1 || q.ny < 1 || q.nz < 1)
    throw InputError(
        "lattice size",
        std::to_string(q.nx) + " x " + std::to_string(q.ny) + " x " + std::to_string(q.nz),
        "at least one sphere along each axis");
  const double s = 2.0 * q.radius;
  for (int k = 0; k < q.nz; ++k)
    for (int j = 0; j < q.ny; ++j)
      for (int i = 0; i < q.nx; ++i)
        sim.add_particle({(i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s}, q.radius, q.density);
  return add_box_walls(sim, {0, 0, 0}, q.upper(), wall_stiffness, wall_friction);
}

}  // namespace sandbridge::dem::sdp
