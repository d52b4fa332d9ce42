#pragma once
// The energy budget of a DEM run (J): what the springs store, what damping and slip dissipate and
// what loads and walls do, kept when Simulation::enable_energy is on, so that a run can show that
// it conserves energy (stored + dissipated = initial + external work).

namespace sandbridge::dem {

/// Energy book-keeping (J), when enabled. Kinetic energy at the integer time from the product of
/// the two half-step velocities, which the central-difference scheme conserves.
struct EnergyBudget {
  double kinetic = 0.0;
  double strain = 0.0;           ///< contact and bond springs now
  double contact_damping = 0.0;  ///< dissipated by dashpots, accumulated
  double friction = 0.0;         ///< dissipated by slip, accumulated
  double local_damping = 0.0;    ///< dissipated by local damping, accumulated
  double external_work = 0.0;    ///< by gravity, external forces and moving walls, accumulated
  double initial = 0.0;          ///< kinetic + strain when book-keeping started
  /// (stored + dissipated - initial - external work) / max(initial + |external work|, tiny).
  double balance_error() const;
};

}  // namespace sandbridge::dem
