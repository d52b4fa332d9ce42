#pragma once
// The DEM performance benchmark: a dense random packing of monodisperse spheres in a periodic
// box (linear contacts with friction and dashpots, no gravity), stepped S times; only the
// stepping is timed.

#include <cstdint>
#include <string>

namespace sandbridge::dem {

struct BenchRequest {
  std::size_t n_particles = 20000;
  long n_steps = 1000;
  int threads = 1;
  bool bonded = false;           ///< bond every contact (parallel bonds, no breakage)
  bool vector_pair_loop = true;  ///< Contact/pair loop = vector (where the build has it)
  std::string packing_file;      ///< LAMMPS data file to use instead of generating a packing
  std::string write_packing;     ///< if set, write the packing used to this LAMMPS data file
  std::uint64_t seed = 1;
  double skin_fraction = 0.05;  ///< Verlet skin / diameter
};

struct BenchResult {
  double particle_steps_per_second = 0.0;
  double bytes_per_particle = 0.0;     ///< (peak RSS after setup and stepping - RSS before) / N
  double contacts_per_particle = 0.0;  ///< coordination number, 2 contacts / N
  int threads = 1;
  std::size_t n_particles = 0;
  long n_steps = 0;
  bool bonded = false;
  std::string pair_loop;  ///< the contact loop that ran: "vector" or "scalar"
  std::size_t n_bonds = 0;
  double time_step = 0.0;         ///< s
  double step_seconds = 0.0;      ///< wall time of the stepping
  double step_cpu_seconds = 0.0;  ///< CPU time of the stepping, all threads (shared machines)
  double setup_seconds = 0.0;     ///< packing generation and setup
  std::size_t n_rebuilds = 0;
  double pairs_per_particle = 0.0;  ///< neighbour-list pairs (half list) per particle  ///<
                                    ///< neighbour list builds during stepping
};

/// Runs the benchmark. Throws InputError for impossible requests.
BenchResult run_dem_benchmark(const BenchRequest& request);

/// Resident set and its peak (bytes) from /proc/self/status; the peak can be reset.
std::size_t resident_bytes();
std::size_t peak_resident_bytes();
void reset_peak_resident();

}  // namespace sandbridge::dem
