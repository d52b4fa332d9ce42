#pragma once
// Virtual compression tests on a cylindrical DEM sample between two platens: unconfined (the
// lateral wall taken away) or triaxial (the lateral wall servo-controlled to the confining
// stress). The platens approach each other at a constant strain rate, slow enough for a
// quasi-static response, while the axial stress, the radial wall strain and the lateral
// strain of the grains are recorded.

#include <functional>
#include <string>
#include <vector>

#include "bridge/calibrate/strength_analysis.h"
#include "dem/core/simulation.h"
#include "dem/packing/equilibrium_parameters.h"
#include "dem/packing/radius_expansion.h"

namespace sandbridge::bridge {

struct CompressionTestSettings {
  double confining_stress = 0.0;    ///< Pa; 0 is an unconfined compression test
  double strain_rate = 0.5;         ///< axial strain rate (1/s) imposed by the platens
  double max_axial_strain = 0.02;   ///< stop here at the latest
  double post_peak_fraction = 0.8;  ///< stop when the deviator falls below this of its peak
  long record_interval = 200;       ///< steps between records
  /// Tolerances and step limit of the confinement stage, servo speed of the walls.
  dem::EquilibriumParameters equilibrium;
};

struct CompressionTestRecord {
  CompressionCurve curve;  ///< lateral strain: from the grains' best-fit displacement gradient
  std::vector<double> radial_wall_strain;  ///< compression positive; 0 when unconfined
  std::vector<double> lateral_stress;      ///< Pa, on the lateral wall
  std::vector<double> broken_bonds;
  std::vector<double> unbalanced_force_ratio;
  std::vector<double> step;
  bool confinement_converged = true;
  long confinement_steps = 0;
  long loading_steps = 0;
  std::string stop_reason;
};

/// Runs one test on `sim` (a copy of the prepared sample, changed by the test). `progress` is
/// called with the axial strain after every record.
CompressionTestRecord run_compression_test(dem::Simulation& sim, const dem::VesselWalls& walls,
                                           const CompressionTestSettings& settings,
                                           const std::function<void(double)>& progress = {});

}  // namespace sandbridge::bridge
