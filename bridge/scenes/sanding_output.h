#pragma once
// What a sanding scene reports: produced sand against time and the clusters it left in, and
// breakout maps (bond breaks in tension and in shear on a horizontal section, as thesis
// Fig. 3.15), each as CSV tables and a plot.

#include <string>

#include "bridge/run/run_context.h"
#include "dem/contact/parallel_bond.h"
#include "dem/production/sand_production.h"

namespace sandbridge::bridge {

/// A horizontal slice of the sample, centred on the well axis.
struct Section {
  double axis_x = 0.0, axis_y = 0.0;  ///< m
  double z_min = -1e300, z_max = 1e300;
  double well_radius = 0.0;  ///< drawn as a circle; 0: none
};

struct BreakCounts {
  std::size_t tension = 0, shear = 0;
};

/// Writes <name>_tension.csv and <name>_shear.csv (break position relative to the axis, time)
/// for the breaks inside the section and up to time t_max, and plots/<name>.png.
BreakCounts write_breakout_map(RunContext& context, const std::string& name,
                               const std::string& title, const dem::BondSet& bonds,
                               const Section& section, double t_max = 1e300);

/// Writes sand_production.csv (time, cumulative mass and grains), produced_clusters.csv (one row
/// per cluster) and plots/sand_production.png; adds the totals to the run's results.
void write_sand_production(RunContext& context, const dem::SandProduction& production,
                           double end_time);

}  // namespace sandbridge::bridge
