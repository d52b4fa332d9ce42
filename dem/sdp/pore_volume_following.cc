#include "dem/sdp/pore_volume_following.h"

#include <algorithm>
#include <cmath>

#include "dem/sdp/water_elements.h"

namespace sandbridge::dem::sdp {

FollowingResult undrained_step_following_pore_volume(WaterElements& water,
                                                     const PoreVolumeFollowing& settings,
                                                     const UndrainedStepDriver& driver) {
  FollowingResult result;
  if (settings.update_interval <= 0) {
    const ConsolidationResult r = driver.equilibrate(settings.max_steps);
    result.converged = r.converged;
    result.steps = r.steps;
    return result;
  }
  const double limit = settings.max_modulus_growth * water.virtual_modulus();
  while (result.steps < settings.max_steps) {
    const long budget = std::min(settings.update_interval, settings.max_steps - result.steps);
    const ConsolidationResult r = driver.equilibrate(budget);
    result.steps += std::max(r.steps, 1L);
    const double u_void = driver.pore_volume_pressure();
    const double u_water = driver.water_pressure();
    const bool agree = std::abs(u_water - u_void) <= settings.tolerance * std::abs(u_void);
    if (r.converged && (agree || result.diverged)) {
      result.converged = agree;
      break;
    }
    if (!agree && u_water > 0.0 && u_void > 0.0 && !result.diverged) {
      const double modulus = water.virtual_modulus() * u_void / u_water;
      if (modulus > limit) {
        // The pore volume is lost faster than stiffer water elements can resist: it goes by
        // rearrangement, at contacts whose overlap does not change. The step finishes with the
        // stiffness it has.
        result.diverged = true;
        continue;
      }
      water.set_virtual_modulus(modulus);
      ++result.updates;
    }
  }
  return result;
}

}  // namespace sandbridge::dem::sdp
