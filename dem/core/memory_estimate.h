#pragma once
// What a DEM sample will hold in memory, estimated before it is allocated, so that a case asking
// for more than the machine has is refused at once with the estimate instead of ending in
// std::bad_alloc or the kernel's out-of-memory kill after minutes of work.

#include <cstddef>
#include <string>

namespace sandbridge::dem {

/// Bytes of a running process before any grain: the program, its libraries (deal.II, Trilinos,
/// HDF5) and the buffers of its output. Measured: 157-161 MB peak for a 500-grain box.
constexpr std::size_t kBaseProcessBytes = 160u << 20;

/// Bytes per grain, with headroom: particle arrays, neighbour list (tangential histories), bonds
/// and their break records, force buffers of a second thread, SPF blocks. Measured 0.85 kB per
/// grain on a loose box (dem-box-consolidation, 500 to 80,000 grains) and 0.7 kB on the
/// bonded, drilled thesis cylinder (57,479 grains, 195 MB); a dense bonded sample on several
/// threads holds about twice the contacts, hence 2 kB.
constexpr std::size_t kBytesPerParticle = 2048;

/// kBaseProcessBytes + kBytesPerParticle n.
double estimated_dem_bytes(double n_particles);

/// What the machine can give the run now: MemAvailable of /proc/meminfo, or the physical memory
/// when that cannot be read.
double available_memory_bytes();

/// Throws InputError naming `parameter` and `value` when a sample of n_particles grains is
/// estimated to need more than the available memory; the message states the estimate and how
/// much is available. `value` is the parameter's value as the user wrote it.
void require_memory_for_particles(const std::string& parameter, const std::string& value,
                                  double n_particles);

}  // namespace sandbridge::dem
