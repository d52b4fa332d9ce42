#pragma once
// Undrained load steps in which the water elements follow the pore volume. The thesis updates
// the water stiffness between load steps (Eq. 4.53-4.55): within a step the water elements act
// on contact overlaps only, so a loose skeleton that compresses by rearrangement (sliding at
// nearly unchanged overlaps) loses pore volume that no water element resists. Applying the same
// update every few hundred DEM steps within the load step makes the water elements carry the
// pressure of the pore-volume change so far (Eq. 4.58-4.59) while the grains move, and the step
// ends when the sample is in equilibrium and the two pressures agree.

#include <functional>

#include "dem/packing/box_sample.h"

namespace sandbridge::dem::sdp {

class WaterElements;

struct PoreVolumeFollowing {
  long update_interval = 0;  ///< DEM steps between updates; 0: none (the thesis's schedule)
  double tolerance = 2e-3;   ///< relative agreement of the two pressures at the end of a step
  long max_steps = 400000;   ///< DEM steps allowed for the load step
  /// Largest factor by which the updates may raise E_w within one step. A loose skeleton that
  /// collapses by rearrangement loses pore volume that no water stiffness on the contacts can
  /// hold (seen: a pore-volume pressure of 3.4 MPa under a 0.1 MPa load, and E_w growing by 40
  /// times per update); beyond the factor the updates stop and the step is reported diverged.
  double max_modulus_growth = 10.0;
};

/// What one undrained load step needs from its scene: `equilibrate(budget)` cycles the sample
/// toward its load for at most `budget` steps and says whether it reached equilibrium;
/// `pore_volume_pressure()` is Eq. 4.58-4.59 since the undrained reference, and
/// `water_pressure()` the pressure the water elements carry now (Eq. 5.1-5.5).
struct UndrainedStepDriver {
  std::function<ConsolidationResult(long budget)> equilibrate;
  std::function<double()> pore_volume_pressure;
  std::function<double()> water_pressure;
};

struct FollowingResult {
  bool converged = false;  ///< equilibrium with the pressures within the tolerance
  long steps = 0;
  int updates = 0;        ///< water stiffness updates within the step
  bool diverged = false;  ///< the updates stopped at max_modulus_growth
};

/// One undrained load step. With update_interval 0 it is a single equilibrate(max_steps).
/// Otherwise, after every interval (or earlier equilibrium) the virtual modulus becomes
/// E_w u_void / u_water (Eq. 4.53-4.55: the water pressure is linear in E_w on the same
/// contacts, up to the wall contacts in series), while both pressures are positive.
FollowingResult undrained_step_following_pore_volume(WaterElements& water,
                                                     const PoreVolumeFollowing& settings,
                                                     const UndrainedStepDriver& driver);

}  // namespace sandbridge::dem::sdp
