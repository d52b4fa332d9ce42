#pragma once
// Small helpers shared by the DEM tests.

#include <cmath>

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

}  // namespace sandbridge::dem::testing
