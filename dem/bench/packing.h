#pragma once
// Dense random packings of monodisperse spheres in a periodic box, for the benchmark and tests:
// random sequential addition at a low solid fraction, then radius expansion (Itasca) with
// frictionless contacts and local damping up to the target solid fraction.

#include <cstdint>
#include <string>
#include <vector>

#include "dem/core/vec3.h"

namespace sandbridge::dem {

struct Packing {
  double box = 0.0;     ///< cube side (m), periodic, lower corner at the origin
  double radius = 0.0;  ///< m
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::size_t size() const { return position.size(); }
};

struct PackingRequest {
  std::size_t n_particles = 1000;
  double radius = 0.5e-3;            ///< m
  double density = 2650.0;           ///< kg/m^3
  double solid_fraction = 0.64;      ///< nominal, counting overlaps
  double contact_stiffness = 1.4e7;  ///< N/m, particle-particle normal stiffness
  std::uint64_t seed = 1;
  int threads = 1;
};

/// Builds the packing; throws InputError for impossible requests (fraction above 0.74, ...).
Packing make_periodic_packing(const PackingRequest& request);

/// Orders particles along cells of about one diameter (z, y, x), for memory locality.
void sort_spatially(Packing& packing);

/// Writes the packing as a LAMMPS data file (atom_style sphere: id type diameter density x y z)
/// with velocities.
void write_lammps_data(const Packing& packing, double density, const std::string& path);
/// Reads a file written by write_lammps_data.
Packing read_lammps_data(const std::string& path);

}  // namespace sandbridge::dem
