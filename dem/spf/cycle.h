#pragma once
// The SPF coupling cycle of section 3.2.2-3.2.3 (Fig. 3.4): solve the flow grid, apply the
// seepage forces, run N DEM steps, update porosity and permeability per block, and repeat until
// the particle counts, permeabilities and porosities of every block change less than a tolerance
// between two iterations (section 3.4.1: 5 %, 10,000 DEM steps per iteration).
//
// The flow is advanced over the DEM time of each iteration (N dt, implicit Euler, Eq. 3.10) with
// d(phi)/dt per block from the porosity change of the last iteration, or solved for its steady
// state when `steady flow` is set.

#include <functional>
#include <memory>
#include <vector>

#include "dem/core/checkpointable.h"
#include "dem/core/parameters.h"
#include "dem/core/simulation.h"
#include "dem/spf/darcy_flow.h"
#include "dem/spf/permeability.h"
#include "dem/spf/seepage.h"

namespace sandbridge::spf {

struct CycleParameters {
  static void declare_parameters(dem::ParameterSchema& schema);
  void parse_parameters(const dem::ParameterValues& values);
  void check() const;

  long dem_steps = 10000;   ///< DEM steps per flow iteration (section 3.4.2)
  double tolerance = 0.05;  ///< convergence on counts, k and phi per block (section 3.4.1)
  int max_iterations = 100;
  bool steady_flow = false;
  SeepageMethod seepage = SeepageMethod::gradient;  ///< how Eq. 3.18 is evaluated
};

struct IterationReport {
  int iteration = 0;
  UpdateChange change;
  BoundaryFluxes fluxes;         ///< of the flow solve of this iteration (m^3/s)
  double flow_seconds = 0.0;     ///< wall-clock time of the flow solve
  double dem_seconds = 0.0;      ///< of the DEM steps (seepage forces included)
  double seepage_seconds = 0.0;  ///< of the seepage forces within the DEM steps
  double update_seconds = 0.0;
  bool converged = false;
};

class SpfCycle : public dem::Checkpointable {
 public:
  /// The simulation must be set up; the cycle registers its seepage coupling with it, so the
  /// cycle must outlive the simulation's stepping (the simulation keeps a pointer).
  SpfCycle(dem::Simulation& sim, DarcyFlow& flow, const PermeabilityParameters& permeability,
           const CycleParameters& cycle);

  /// Measures the blocks (phi_0, counts), gives the flow the measured porosity and k_0.
  void initialise();
  /// One iteration: solve_flow(), run_dem_steps(), update_blocks(), as below.
  IterationReport iterate();

  // The phases of an iteration, which a coupled scene (the near field of a hybrid run) composes
  // with its own exchange between them. `stage` is the DEM time of the iteration (s); 0 solves
  // the flow for its steady state and gives no porosity rate.
  /// The flow solve: steady, or implicit Euler over `stage`; the boundary fluxes it gives.
  BoundaryFluxes solve_flow(double stage);
  /// N DEM steps (the stepper's, with the seepage forces of the last flow solve).
  void run_dem_steps();
  /// Porosity and permeability per block from the particles (Eq. 3.19-3.23), handed to the flow
  /// where they changed, and d(phi)/dt over `stage` (Eq. 3.10's source); the relative changes.
  UpdateChange update_blocks(double stage);
  /// DEM time of one iteration of N steps (s).
  double stage_length() const;
  /// Iterates until converged or max_iterations; returns every iteration's report.
  std::vector<IterationReport> run();

  /// Replaces how the N DEM steps of an iteration are run (default: Simulation::step(N)); a
  /// sanding scene passes one that removes produced grains between steps.
  void set_dem_stepper(std::function<void(dem::Simulation&, long)> stepper) {
    stepper_ = std::move(stepper);
  }

  const PermeabilityUpdate& permeability() const { return update_; }
  const SeepageCoupling& seepage() const { return seepage_; }
  int iterations() const { return iteration_; }

  /// Section "spf_cycle": the iteration count, the porosities of the last iteration (for
  /// d(phi)/dt), the permeability update and the seepage coupling as subsections. The flow and
  /// the simulation are sections of their own. Restore it into a cycle built on the restored
  /// flow grid; it then continues bit-identically.
  std::string checkpoint_section() const override { return "spf_cycle"; }
  void save_checkpoint(dem::SectionWriter& out) const override;
  void load_checkpoint(const dem::SectionReader& in) override;

 private:
  dem::Simulation& sim_;
  DarcyFlow& flow_;
  CycleParameters p_;
  PermeabilityUpdate update_;
  SeepageCoupling seepage_;
  std::vector<double> previous_porosity_;
  std::function<void(dem::Simulation&, long)> stepper_;
  int iteration_ = 0;
  bool initialised_ = false;
};

}  // namespace sandbridge::spf
