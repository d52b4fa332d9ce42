#pragma once
// Small helpers shared by the DEM tests.

#include <cmath>
#include <cstdint>
#include <random>

#include "dem/core/simulation.h"

namespace sandbridge::dem::testing {

inline double relative_error(double computed, double exact) {
  return std::abs(computed - exact) / std::abs(exact);
}

/// A simulation with no gravity and no local damping, as the closed-form impacts assume.
inline void make_undamped(Simulation& sim) {
  sim.integration().local_damping = 0.0;
  sim.integration().gravity = {0.0, 0.0, 0.0};
}

/// n^3 spheres of radius r (density 2650 kg/m^3) on a simple cubic lattice of spacing a in a
/// periodic box, each moved by up to jitter r along each axis and given a random velocity of up
/// to 1 cm/s per component; linear contacts of kn = 1.4e7 N/m, friction 0.5, restitution 0.5,
/// no local damping.
inline void periodic_lattice(Simulation& sim, int n, double r, double a, double jitter,
                             std::uint64_t seed) {
  sim.domain().set({0, 0, 0}, {n * a, n * a, n * a}, {true, true, true});
  sim.contact().contact_modulus = 1.4e7 / (2.0 * r);  // contact kn = 1.4e7 N/m
  sim.contact().friction = 0.5;
  sim.contact().restitution = 0.5;
  sim.integration().local_damping = 0.0;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const auto p = sim.add_particle(
            {(i + 0.5) * a + jitter * r * u(rng), (j + 0.5) * a + jitter * r * u(rng),
             (k + 0.5) * a + jitter * r * u(rng)},
            r, 2650.0);
        sim.particles().set_velocity(p, {0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)});
      }
}

}  // namespace sandbridge::dem::testing
