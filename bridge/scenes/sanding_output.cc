#include "bridge/scenes/sanding_output.h"

#include <map>

namespace sandbridge::bridge {

BreakCounts write_breakout_map(RunContext& context, const std::string& name,
                               const std::string& title, const dem::BondSet& bonds,
                               const Section& section, double t_max) {
  CsvTable tension, shear;
  tension.columns = shear.columns = {"x [m]", "y [m]", "z [m]", "time [s]"};
  for (const dem::BondBreak& b : bonds.breaks) {
    if (b.time > t_max || b.position.z < section.z_min || b.position.z > section.z_max)
      continue;
    std::vector<double> row{b.position.x - section.axis_x, b.position.y - section.axis_y,
                            b.position.z, b.time};
    (b.mode == dem::BondFailure::tension ? tension : shear).rows.push_back(std::move(row));
  }
  context.write_csv(name + "_tension.csv", tension);
  context.write_csv(name + "_shear.csv", shear);

  PlotSpec plot;
  plot.title = title;
  plot.xlabel = "x [mm]";
  plot.ylabel = "y [mm]";
  plot.x_scale = plot.y_scale = 1e3;
  plot.equal_aspect = true;
  if (section.well_radius > 0.0)
    plot.circles = {section.well_radius};
  plot.series = {{name + "_tension.csv", "x [m]", "y [m]",
                  "tension (" + std::to_string(tension.rows.size()) + ")", "r."},
                 {name + "_shear.csv", "x [m]", "y [m]",
                  "shear (" + std::to_string(shear.rows.size()) + ")", "b."}};
  context.plot(name, plot);
  return {tension.rows.size(), shear.rows.size()};
}

void write_sand_production(RunContext& context, const dem::SandProduction& production,
                           double end_time) {
  CsvTable history;
  history.columns = {"time [s]", "cumulative sand [kg]", "cumulative grains [1]"};
  for (const dem::ProductionSample& s : production.history())
    history.rows.push_back({s.time, s.cumulative_mass, static_cast<double>(s.cumulative_grains)});
  // Close the staircase at the end of the run so the plot shows the final plateau.
  history.rows.push_back({end_time, production.cumulative_mass(),
                          static_cast<double>(production.cumulative_grains())});
  context.write_csv("sand_production.csv", history);

  CsvTable clusters;
  clusters.columns = {"time [s]", "grains [1]", "mass [kg]"};
  std::map<std::uint32_t, std::size_t> size_histogram;
  for (const dem::ProducedCluster& c : production.clusters()) {
    clusters.rows.push_back({c.time, static_cast<double>(c.grains), c.mass});
    ++size_histogram[c.grains];
  }
  context.write_csv("produced_clusters.csv", clusters);

  auto& res = context.results();
  res["produced_sand_kg"] = production.cumulative_mass();
  res["produced_grains"] = production.cumulative_grains();
  res["produced_clusters"] = production.clusters().size();
  nlohmann::json histogram = nlohmann::json::object();
  for (const auto& [size, count] : size_histogram)
    histogram[std::to_string(size)] = count;
  res["produced_cluster_sizes"] = histogram;

  PlotSpec plot;
  plot.title = "Cumulative sand production";
  plot.xlabel = "time [s]";
  plot.ylabel = "produced sand [g]";
  plot.y_scale = 1e3;
  plot.series = {{"sand_production.csv", "time [s]", "cumulative sand [kg]", "produced sand", "-"}};
  context.plot("sand_production", plot);
}

}  // namespace sandbridge::bridge
