// sandbridge study hybrid-vs-dem through the command line, on a cylinder small enough for ctest:
// 8 mm hole, 40 mm outer radius, 6 mm slab, 40 MPa, the DEM material's calibrated Risnes input.
// Pure DEM holds about 5,700 grains to 40 mm; the hybrid with a 19 mm DEM zone about 1,300.
// - The study's tables carry what each run's own summary.json says (grains, error, plastic
//   radius), the hybrid minus pure DEM and the speed-up as their ratio.
// - Both models follow Risnes where it is elastic (mean sigma_theta error below 10 %).
// - Bad input (radii, seeds, two different Risnes inputs) exits 2 naming it, before any run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"

namespace fs = std::filesystem;

using sandbridge::testing::run_cli;

namespace {

std::string source(const std::string& path) {
  return std::string(SANDBRIDGE_SOURCE_DIR) + "/" + path;
}

/// The study's command for the 40 mm cylinder, with `extra` options.
std::string study(const fs::path& dir, const std::string& extra) {
  return "study hybrid-vs-dem " + source("cases/hybrid-twc/hybrid-twc-small.prm") + " --dem " +
         source("cases/twc-risnes/twc-risnes-small.prm") + " --quiet --output " + dir.string() +
         " --set 'Sanding test/Sigma H=40e6' --set 'Sanding test/Sigma h=40e6'"
         " --set 'Sanding test/axial stress=40e6'"
         " --hybrid-set 'Far field/outer radius=0.04'"
         " --dem-set 'Packing/outer radius=0.04' --dem-set 'SPF/Flow grid/outer radius=0.04'"
         " --dem-set 'Sanding test/profile rings=8'"
         " --dem-set 'Analytic reference/Cohesion=1.57e6'"
         " --dem-set 'Analytic reference/Friction angle=44'"
         " --dem-set 'Analytic reference/Poisson ratio=0.3' " +
         extra;
}

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-study-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

}  // namespace

TEST(StudyHybridVsDem, TablesCarryEachRunsResultsAndBothModelsFollowRisnes) {
  const fs::path dir = scratch("run");
  const auto result = run_cli(study(dir, "--radii 0.019 --seeds 1"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json summary = read_json(dir / "summary.json");
  const nlohmann::json& configurations = summary["results"]["configurations"];
  ASSERT_EQ(configurations.size(), 2u);
  const nlohmann::json& dem = configurations[0];
  const nlohmann::json& hybrid = configurations[1];
  EXPECT_EQ(dem["model"], "pure DEM");
  EXPECT_EQ(hybrid["model"], "hybrid");

  const nlohmann::json dem_run = read_json(dir / "runs/dem-seed1/summary.json")["results"];
  const nlohmann::json hybrid_run = read_json(dir / "runs/hybrid-r19mm-seed1/summary.json");
  EXPECT_EQ(dem["grains"]["mean"].get<double>(), dem_run["grains"].get<double>());
  EXPECT_EQ(dem["sigma_theta_error"]["mean"].get<double>(),
            dem_run["dry"]["elastic_sigma_theta_mean_relative_error"].get<double>());
  EXPECT_EQ(hybrid["plastic_radius_m"]["mean"].get<double>(),
            hybrid_run["results"]["plastic_radius_dem_m"].get<double>());
  EXPECT_EQ(hybrid["wall_seconds"]["mean"].get<double>(),
            hybrid_run["wall_time_seconds"].get<double>());
  EXPECT_LT(hybrid["grains"]["mean"].get<double>(), 0.5 * dem["grains"]["mean"].get<double>());
  EXPECT_DOUBLE_EQ(
      hybrid["hybrid_minus_pure_dem"]["speed_up"].get<double>(),
      dem["wall_seconds"]["mean"].get<double>() / hybrid["wall_seconds"]["mean"].get<double>());
  EXPECT_DOUBLE_EQ(hybrid["hybrid_minus_pure_dem"]["sigma_theta_error_points"].get<double>(),
                   hybrid["sigma_theta_error"]["mean"].get<double>() -
                       dem["sigma_theta_error"]["mean"].get<double>());
  EXPECT_LT(dem["sigma_theta_error"]["mean"].get<double>(), 0.10);
  EXPECT_LT(hybrid["sigma_theta_error"]["mean"].get<double>(), 0.10);
  for (const char* f :
       {"hybrid_vs_dem.csv", "hybrid_vs_dem_summary.csv", "plots/hybrid_vs_dem.png", "log.txt"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  fs::remove_all(dir);
}

TEST(StudyHybridVsDem, BadRadiiSeedsOrTwoRisnesInputsAreRefusedBeforeAnyRun) {
  const fs::path dir = scratch("bad");
  const auto radii = run_cli(study(dir, "--radii 0.019,-1"));
  EXPECT_EQ(radii.exit_code, 2);
  EXPECT_NE(radii.output.find("--radii"), std::string::npos) << radii.output;
  const auto seeds = run_cli(study(dir, "--seeds 0"));
  EXPECT_EQ(seeds.exit_code, 2);
  EXPECT_NE(seeds.output.find("--seeds"), std::string::npos) << seeds.output;
  const auto reference = run_cli(study(dir, "--dem-set 'Analytic reference/Cohesion=4.3e6'"));
  EXPECT_EQ(reference.exit_code, 2);
  EXPECT_NE(reference.output.find("Analytic reference/Cohesion"), std::string::npos)
      << reference.output;
  EXPECT_FALSE(fs::exists(dir));
}
