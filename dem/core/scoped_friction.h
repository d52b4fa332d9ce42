#pragma once
// Settings of the engine for one stage of a run: a friction coefficient, for example a
// frictionless consolidation that makes a sample dense before its bonds are installed, after
// which the material's own friction applies again; the blow-up watch's step-length bound, off
// while radius expansion grows the grains.

#include "dem/core/simulation.h"

namespace sandbridge::dem {

/// Sets the particle-particle friction coefficient of `sim` (Simulation::set_friction:
/// dimensionless, 0 <= mu < infinity) for the lifetime of this object and restores the
/// coefficient it found when it is destroyed, also when an exception leaves the scope:
///
///   {
///     const ScopedFriction packing(sim, 0.0);
///     consolidate_box(sim, ...);
///   }  // the previous friction again
///
/// Give the object a name: a temporary restores at the end of its own statement. The simulation
/// must outlive it; overrides nest, each restoring what it found. Wall friction is not touched.
/// A checkpoint written inside the scope stores the overriding coefficient.
class ScopedFriction {
 public:
  ScopedFriction(Simulation& sim, double mu) : sim_(sim), previous_(sim.friction()) {
    sim.set_friction(mu);
  }
  /// Puts back exactly the coefficient found (not checked again, so that this cannot throw).
  ~ScopedFriction() { sim_.contact().friction = previous_; }
  ScopedFriction(const ScopedFriction&) = delete;
  ScopedFriction& operator=(const ScopedFriction&) = delete;

  double previous() const { return previous_; }  ///< the coefficient restored at the end

 private:
  Simulation& sim_;
  double previous_;
};

/// The blow-up watch's step-length bound (Simulation::set_step_length_watch) on or off for the
/// lifetime of this object, restored as found when it is destroyed; as ScopedFriction.
class ScopedStepLengthWatch {
 public:
  ScopedStepLengthWatch(Simulation& sim, bool on) : sim_(sim), previous_(sim.step_length_watch()) {
    sim.set_step_length_watch(on);
  }
  ~ScopedStepLengthWatch() { sim_.set_step_length_watch(previous_); }
  ScopedStepLengthWatch(const ScopedStepLengthWatch&) = delete;
  ScopedStepLengthWatch& operator=(const ScopedStepLengthWatch&) = delete;

 private:
  Simulation& sim_;
  bool previous_;
};

}  // namespace sandbridge::dem
