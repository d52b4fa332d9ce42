#pragma once
// Per-particle fields for the snapshots (ParaView): contact force magnitude, stress tensor per
// particle (thesis Eq. 4.24 applied to one particle), number of bonded neighbours; and the
// broken bonds as a point set of their own.

#include "dem/io/particle_snapshot.h"

namespace sandbridge::dem {

class Simulation;

/// Fields per particle index, for SnapshotSeries::write_particles:
/// - "contact force magnitude" (N): sum over the particle's contacts, wall contacts and intact
///   bonds of |f|, the elastic force of each (a bonded contact counts twice: contact and bond);
/// - "stress" (Pa, tensor xx xy xz yx ... , compression positive) and "mean stress" (Pa):
///   sigma_p = -1/V_p sum_c sym((x_c - x_p) (x) f_c), Eq. 4.24 for the region of one particle,
///   whose average over a sample weighted by V_p is the sample's average stress;
/// - "bonded neighbours" (1): intact bonds of the particle.
PointFields particle_fields(const Simulation& sim);

/// Writes the breaks recorded so far as one point set (a time series entry at time `time`):
/// position (the bond centre when it broke), "time" (s), "mode" (1 tension, 2 shear) and the
/// stable ids "id i" and "id j" of the two particles.
void write_broken_bonds(SnapshotSeries& series, const Simulation& sim, double time);

}  // namespace sandbridge::dem
