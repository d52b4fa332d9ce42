// Sanding reports: the breakout map keeps the breaks of its section, split by failure mode, and
// the production tables carry the recorded totals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "bridge/scenes/sanding_output.h"

using namespace sandbridge;
using namespace sandbridge::bridge;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::size_t data_lines(const fs::path& csv) {
  std::ifstream in(csv);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);)
    ++n;
  return n - 1;  // header
}

}  // namespace

TEST(SandingOutput, BreakoutMapKeepsTheBreaksOfItsSectionByMode) {
  const fs::path dir = fresh_dir("breakout");
  {
    RunContext context(dir, true);
    dem::BondSet bonds;
    using dem::BondFailure;
    bonds.breaks = {{0.1, {0.010, 0.0, 0.000}, BondFailure::tension, 0, 1},
                    {0.2, {0.011, 0.0, 0.004}, BondFailure::shear, 1, 2},
                    {0.3, {0.012, 0.0, 0.001}, BondFailure::shear, 2, 3},
                    {0.4, {0.013, 0.0, 0.009}, BondFailure::tension, 3, 4},   // above the section
                    {0.9, {0.014, 0.0, 0.002}, BondFailure::tension, 4, 5}};  // after t_max
    Section section;
    section.axis_x = 0.01;
    section.z_min = -0.005;
    section.z_max = 0.005;
    section.well_radius = 0.008;
    const BreakCounts n =
        write_breakout_map(context, "breakout", "test", bonds, section, /*t_max=*/0.5);
    EXPECT_EQ(n.tension, 1u);
    EXPECT_EQ(n.shear, 2u);
    context.finish({});
  }
  EXPECT_EQ(data_lines(dir / "breakout_tension.csv"), 1u);
  EXPECT_EQ(data_lines(dir / "breakout_shear.csv"), 2u);
  std::ifstream in(dir / "breakout_tension.csv");
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(row.substr(0, row.find(',')), "0");  // x relative to the axis
  fs::remove_all(dir);
}

TEST(SandingOutput, ProductionTablesCarryTheRecordedTotals) {
  const fs::path dir = fresh_dir("production");
  dem::Simulation sim;
  sim.integration().local_damping = 0.0;
  for (int i = 0; i < 4; ++i)
    sim.add_particle({1e-3 * (i + 1), 0, 0}, 0.4e-3, 2650);
  sim.setup();
  dem::ProductionParameters p;
  p.well_radius = 2.5e-3;
  dem::SandProduction production(p);
  production.remove_produced(sim);
  {
    RunContext context(dir, true);
    write_sand_production(context, production, 1.0);
    EXPECT_EQ(context.results()["produced_grains"], 2u);
    EXPECT_DOUBLE_EQ(context.results()["produced_sand_kg"].get<double>(),
                     production.cumulative_mass());
    EXPECT_EQ(context.results()["produced_cluster_sizes"]["1"], 2u);
    context.finish({});
  }
  EXPECT_EQ(data_lines(dir / "produced_clusters.csv"), 2u);
  EXPECT_EQ(data_lines(dir / "sand_production.csv"), 3u);  // start, the check, the end
  fs::remove_all(dir);
}
