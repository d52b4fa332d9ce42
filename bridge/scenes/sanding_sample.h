#pragma once
// The sanding sample: a bonded DEM thick-walled cylinder or block, packed by radius expansion,
// consolidated to a low bonding stress, bonded, and consolidated by servo walls to the far-field
// effective stresses (thesis section 3.4.1), then drilled and brought to equilibrium. Shared by
// the SPF sanding scene and the hybrid scene, which hands the same loaded sample to a far field.

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "bridge/analytic/risnes.h"
#include "dem/core/simulation.h"
#include "dem/packing/drilling.h"
#include "dem/packing/radius_expansion.h"
#include "dem/production/sand_production.h"

namespace dealii {
class ParameterHandler;
}

namespace sandbridge::bridge {

class RunContext;
class Progress;
struct DemMaterial;

/// How the sample is loaded, drilled and measured ("Sanding test"); the material is DemMaterial's.
struct SandingTest {
  double well_radius = 0.008;    ///< m, drilled hole
  double sigma_H = 60e6;         ///< Pa, effective, x walls of a block; radial of a cylinder
  double sigma_h = 60e6;         ///< Pa, y walls of a block
  double axial_stress = 60e6;    ///< Pa, platens during consolidation (then held fixed)
  double bonding_stress = 1e6;   ///< Pa, isotropic, at which the bonds are made
  long drilling_ramp_steps = 0;  ///< stiffness ramp before the hole's grains are removed
  // From the "Equilibrium" subsection (dem::EquilibriumParameters), for every stage after the
  // packing: both consolidations and the equilibrium after drilling.
  double stress_tolerance = 0.01;
  double force_tolerance = 0.01;
  long max_equilibrium_steps = 200000;
  double servo_max_velocity = 1.0;  ///< m/s
  bool flow = true;                 ///< couple the Darcy flow after the dry state
  int profile_rings = 8;
  double profile_ring_growth = 1.0;  ///< width of a ring over the one inside it
  int profile_sectors = 12;
  double profile_margin = 0.0;  ///< m kept free of rings next to the walls
  int threads = 1;

  /// "Sanding test", "Equilibrium" and, for the Risnes reference, "Analytic reference".
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(const dealii::ParameterHandler& prm);
};

/// The macro material of "Analytic reference" (c, phi in radians, nu, beta); the geometry,
/// loads and flow of the RisnesInput are the scene's to fill in.
RisnesInput parse_analytic_reference(const dealii::ParameterHandler& prm);

/// Centre of the sample's well axis and the radius of the largest circle inside the sample.
struct SampleFrame {
  double axis_x = 0.0, axis_y = 0.0;
  double bottom = 0.0, height = 0.0;
  double outer_radius = 0.0;
};
SampleFrame frame_of(const dem::Vessel& vessel);

/// The lateral walls keep their stresses by servo; the platens stay where consolidation left
/// them (plane strain between fixed platens, section 3.3.2).
void hold_platens(dem::Simulation& sim, const dem::VesselWalls& walls);
/// Servo targets of the lateral walls (Pa): sigma_H on the x walls of a block or the radial wall
/// of a cylinder, sigma_h on the y walls of a block.
void set_lateral_targets(dem::Simulation& sim, const dem::VesselWalls& walls, double sigma_H,
                         double sigma_h);
/// Mean normal stress of the lateral walls toward which sigma_H is applied (Pa).
double lateral_stress_H(const dem::Simulation& sim, const dem::VesselWalls& walls);

struct EquilibriumResult {
  bool converged = false;
  long steps = 0;
  double unbalanced_force_ratio = 0.0;
};

/// Cycles (removing produced grains) until the unbalanced-force ratio is below the tolerance
/// and the servo walls' stresses are within tolerance of their targets, or the step limit.
EquilibriumResult equilibrate(dem::Simulation& sim, dem::SandProduction& production,
                              const SandingTest& test, Progress& progress);

/// The bonded sample under the far-field stresses, before drilling.
struct LoadedSample {
  dem::VesselWalls walls;
  std::size_t n_grains = 0;
  std::size_t n_bonds = 0;
  bool consolidated = false;  ///< the far-field consolidation converged
};

/// Packs, consolidates to the bonding stress (with the packing friction), bonds and consolidates
/// to the far-field stresses; logs each stage and adds the time to the "sample" phase.
LoadedSample prepare_loaded_sample(const DemMaterial& material, const SandingTest& test,
                                   dem::Simulation& sim, RunContext& context);

/// Drills the hole on the sample's axis (the grains inside are removed) and logs the count.
dem::DrillResult drill_well(const SampleFrame& frame, const SandingTest& test, dem::Simulation& sim,
                            RunContext& context);

/// Shows the progress of a phase of many step() calls against a step budget (its upper bound)
/// while it lives: packing and consolidation end at equilibrium, often well before the budget.
class StepProgress {
 public:
  StepProgress(dem::Simulation& sim, RunContext& context, const std::string& label, long budget);
  ~StepProgress();
  StepProgress(const StepProgress&) = delete;
  StepProgress& operator=(const StepProgress&) = delete;

 private:
  dem::Simulation& sim_;
  std::unique_ptr<Progress> progress_;
};

/// Wall-clock seconds since t0.
double seconds_since(std::chrono::steady_clock::time_point t0);

}  // namespace sandbridge::bridge
