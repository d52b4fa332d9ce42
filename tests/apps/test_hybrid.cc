// The hybrid thick-walled cylinder through the command line (cases/hybrid-twc, small variant:
// DEM grains in the inner 20 mm, a plane-strain FEM far field to 80 mm, dry).
// - Both load steps (reference state, drilled) converge in the coupling scheme.
// - The mean plastic radius (sigma_theta peak) over the seeds is Risnes's within 15 %.
// - Patch test before drilling: the band displacement and force increments under an isotropic
//   load step follow the two-material closed form with the DEM's probed stiffness.
// - Half-cylinder equilibrium through both models: integral of sigma_theta from R_w to R_far
//   equals R_far sigma_0, whatever the material; a band that loses or creates force fails it.
// - The far field's sigma_theta against Risnes (1982) with the DEM material's calibrated c and
//   phi (cases/castlegate) where Risnes is elastic: within 5 % on average.
// - With flow (P_0 = 10 MPa at R_far, P_w = 0): the coupled steady flow of the first SPF
//   iteration, every block still at k_0, against the closed form of radial flow through both
//   models (pressure within 1 % of P_0 - P_w, well inflow and interface flux within 2 %, the
//   flux one model passes the flux the other receives); half-cylinder equilibrium in total
//   stress; the far field's sigma'_theta against Risnes with flow.
// - The wellbore (cases/wellbore): grains, DEM zone and slab scaled by 12.5 from the small
//   cylinder keep the material (the stiffness probe reads the small cylinder's modulus); the
//   drawdown schedule runs through both models with the checks above.
// - Bad band, grid or drawdown input stops with exit 2 naming the parameter.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"

namespace fs = std::filesystem;

using sandbridge::testing::run_cli;

namespace {

std::string case_file() {
  return std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/hybrid-twc/hybrid-twc-small.prm";
}

std::string flow_case_file() {
  return std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/hybrid-twc/hybrid-twc-flow-small.prm";
}

std::string wellbore_case_file() {
  return std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/wellbore/wellbore.prm";
}

nlohmann::json results_of(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in)["results"];
}

std::string at_40_mpa() {
  return " --set 'Sanding test/Sigma H=40e6' --set 'Sanding test/Sigma h=40e6'"
         " --set 'Sanding test/axial stress=40e6'";
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-hybrid-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

}  // namespace

// At 40 MPa, where every small sample stood in the pure-DEM seed test (test_sanding.cc), over
// three samples (grains and bonds drawn anew): a DEM result near failure is a distribution.
TEST(HybridTwc, ConvergesBalancesHalfTheCylinderAndFollowsRisnesOverSeeds) {
  double plastic_radius_sum = 0.0, risnes_radius = 0.0;
  const int n_seeds = 3;
  for (int seed = 1; seed <= n_seeds; ++seed) {
    const fs::path dir = scratch("seed" + std::to_string(seed));
    const std::string s = std::to_string(seed);
    const auto result =
        run_cli("run " + case_file() + " --quiet --output " + dir.string() +
                " --set 'Packing/seed=" + s + "' --set 'Bonding/seed=" + s + "'" + at_40_mpa());
    ASSERT_EQ(result.exit_code, 0) << "seed " << seed << ": " << result.output;
    std::ifstream in(dir / "summary.json");
    const nlohmann::json r = nlohmann::json::parse(in)["results"];
    for (const auto& window : r["coupling"]["windows"])
      EXPECT_TRUE(window["converged"].get<bool>()) << "seed " << seed << ": " << window.dump();
    // The rings and points are midpoint sums over 2-3 mm; 2 % allows for that.
    EXPECT_LT(r["hoop_force_balance_relative_error"].get<double>(), 0.02) << "seed " << seed;
    EXPECT_LT(r["elastic_sigma_theta_error"]["far_field_mean"].get<double>(), 0.05)
        << "seed " << seed;
    // Patch test: an isotropic increment at R_far on the undrilled composite against the closed
    // form of a disc with the DEM's probed stiffness bonded to the far field. The probe and the
    // patch see the same grains under slightly different paths; 15 % (measured 0.6-9.6 %).
    EXPECT_LT(r["patch_test"]["displacement_relative_error"].get<double>(), 0.15)
        << "seed " << seed;
    EXPECT_LT(r["patch_test"]["band_force_increment_relative_error"].get<double>(), 0.15)
        << "seed " << seed;
    plastic_radius_sum += r["plastic_radius_dem_m"].get<double>();
    risnes_radius = r["plastic_radius_risnes_m"].get<double>();
    for (const char* f : {"profile_hybrid.csv", "far_field.vtu", "particles/particles.xdmf"})
      EXPECT_TRUE(fs::exists(dir / f)) << f;
    fs::remove_all(dir);
  }
  // The sigma_theta peak is read off 2 mm rings across a plastic zone about 4.6 mm thick: 15 %.
  EXPECT_NEAR(plastic_radius_sum / n_seeds, risnes_radius, 0.15 * risnes_radius);
}

// Flow through both models at 40 MPa effective and P_0 = 10 MPa, over three samples.
TEST(HybridTwc, FlowThroughBothModelsMeetsRadialFlowAndBalancesTotalStressOverSeeds) {
  double far_error_sum = 0.0;
  const int n_seeds = 3;
  for (int seed = 1; seed <= n_seeds; ++seed) {
    const fs::path dir = scratch("flow" + std::to_string(seed));
    const std::string s = std::to_string(seed);
    const auto result =
        run_cli("run " + flow_case_file() + " --quiet --output " + dir.string() +
                " --set 'Packing/seed=" + s + "' --set 'Bonding/seed=" + s + "'" + at_40_mpa());
    ASSERT_EQ(result.exit_code, 0) << "seed " << seed << ": " << result.output;
    std::ifstream in(dir / "summary.json");
    const nlohmann::json r = nlohmann::json::parse(in)["results"];
    const nlohmann::json& w = r["with_flow"];
    ASSERT_FALSE(w["iterations"].empty());
    for (const auto& it : w["iterations"]) {
      EXPECT_TRUE(it["flow"]["converged"].get<bool>()) << "seed " << seed << ": " << it.dump();
      EXPECT_TRUE(it["mechanics"]["converged"].get<bool>()) << "seed " << seed << ": " << it.dump();
    }
    // Both discretisations of ln r (geometric blocks, graded cells): measured 0.16 % and 0.24 %.
    const nlohmann::json& c = w["first_iteration_against_closed_form"];
    EXPECT_LT(c["pressure_max_error_near_field"].get<double>(), 0.01) << "seed " << seed;
    EXPECT_LT(c["pressure_max_error_far_field"].get<double>(), 0.01) << "seed " << seed;
    EXPECT_LT(c["well_inflow_relative_error"].get<double>(), 0.02) << "seed " << seed;
    EXPECT_LT(c["interface_flux_relative_error"].get<double>(), 0.02) << "seed " << seed;
    // What the grid passes the far field receives, to the flow coupling's tolerance (1e-3).
    EXPECT_LT(c["flux_continuity_relative_error"].get<double>(), 2e-3) << "seed " << seed;
    EXPECT_LT(w["hoop_force_balance_relative_error"].get<double>(), 0.02) << "seed " << seed;
    far_error_sum += w["elastic_sigma_theta_error"]["far_field_mean"].get<double>();
    EXPECT_TRUE(fs::exists(dir / "profile_hybrid_flow.csv"));
    fs::remove_all(dir);
  }
  // Risnes takes one permeability; the blocks at the hole sand to 100 D. Seeds 1-5 measured
  // 3.3-5.1 %, mean 4.3 %.
  EXPECT_LT(far_error_sum / n_seeds, 0.05);
}

TEST(HybridWellbore, ScaledGrainsKeepTheMaterialAndTheDrawdownRunsThroughBothModels) {
  const fs::path wellbore = scratch("wellbore"), cylinder = scratch("cylinder");
  const auto w = run_cli("run " + wellbore_case_file() + " --quiet --output " + wellbore.string());
  ASSERT_EQ(w.exit_code, 0) << w.output;
  // The small cylinder at the wellbore's stress: the same sample 12.5 times smaller.
  const auto c = run_cli("run " + case_file() + " --quiet --output " + cylinder.string() +
                         " --set 'Sanding test/Sigma H=30e6' --set 'Sanding test/Sigma h=30e6'"
                         " --set 'Sanding test/axial stress=30e6'");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const nlohmann::json rw = results_of(wellbore), rc = results_of(cylinder);
  const double k_wellbore = rw["stiffness"]["dem_in_plane_bulk_modulus_Pa"].get<double>();
  const double k_cylinder = rc["stiffness"]["dem_in_plane_bulk_modulus_Pa"].get<double>();
  // Exactly similar in exact arithmetic; round-off makes the scaled sample another realization
  // of the same material. Seeds 1-4 measured pair differences of 0.01-3.4 % and means within
  // 0.4 %, against a seed-to-seed spread of K of 2.4 % (standard deviation): 5 %.
  EXPECT_NEAR(k_wellbore, k_cylinder, 0.05 * k_cylinder);

  const nlohmann::json& flow = rw["with_flow"];
  ASSERT_EQ(flow["drawdown_steps"].size(), 3u);
  double previous_inflow = 0.0;
  for (const auto& step : flow["drawdown_steps"]) {
    for (const auto& it : step["iterations"]) {
      EXPECT_TRUE(it["flow"]["converged"].get<bool>()) << it.dump();
      EXPECT_TRUE(it["mechanics"]["converged"].get<bool>()) << it.dump();
    }
    // A lower well pressure draws more fluid (Darcy: the rate follows P_0 - P_w).
    const double inflow = step["iterations"].back()["well_inflow_m3_per_s"].get<double>();
    EXPECT_GT(inflow, previous_inflow) << step.dump();
    previous_inflow = inflow;
  }
  const nlohmann::json& check = flow["first_iteration_against_closed_form"];
  EXPECT_LT(check["pressure_max_error_near_field"].get<double>(), 0.01);
  EXPECT_LT(check["pressure_max_error_far_field"].get<double>(), 0.01);
  EXPECT_LT(check["well_inflow_relative_error"].get<double>(), 0.02);
  EXPECT_LT(flow["hoop_force_balance_relative_error"].get<double>(), 0.02);
  EXPECT_LT(flow["elastic_sigma_theta_error"]["far_field_mean"].get<double>(), 0.05);
  for (const char* f : {"plots/sand_curve.png", "plots/breakout.png", "profile_hybrid_flow.csv",
                        "far_field.vtu", "particles/particles.xdmf"})
    EXPECT_TRUE(fs::exists(wellbore / f)) << f;
  fs::remove_all(wellbore);
  fs::remove_all(cylinder);
}

TEST(HybridTwc, ABandNarrowerThanTwoGrainsOrAFarFieldInsideTheDemZoneIsRefused) {
  const fs::path dir = scratch("bad");
  const auto narrow = run_cli("run " + case_file() + " --quiet --output " + dir.string() +
                              " --set 'Overlap band/width=0.001'");
  EXPECT_EQ(narrow.exit_code, 2);
  EXPECT_NE(narrow.output.find("Overlap band/width"), std::string::npos) << narrow.output;
  const auto small = run_cli("run " + case_file() + " --quiet --output " + dir.string() +
                             " --set 'Far field/outer radius=0.03'");
  EXPECT_EQ(small.exit_code, 2);
  EXPECT_NE(small.output.find("Far field/outer radius"), std::string::npos) << small.output;
  // The flow grid must end where the band begins (R_b1 = 20 - 4 mm).
  const auto grid = run_cli("run " + flow_case_file() + " --quiet --output " + dir.string() +
                            " --set 'SPF/Flow grid/outer radius=0.02'");
  EXPECT_EQ(grid.exit_code, 2);
  EXPECT_NE(grid.output.find("SPF/Flow grid/outer radius"), std::string::npos) << grid.output;
  EXPECT_NE(grid.output.find("0.016"), std::string::npos) << grid.output;
  // A drawdown schedule must lower the well pressure step by step.
  const auto rising = run_cli("run " + wellbore_case_file() + " --quiet --output " + dir.string() +
                              " --set 'Drawdown/well pressures=14e6; 15e6'");
  EXPECT_EQ(rising.exit_code, 2);
  EXPECT_NE(rising.output.find("Drawdown/well pressures"), std::string::npos) << rising.output;
  const auto text = run_cli("run " + wellbore_case_file() + " --quiet --output " + dir.string() +
                            " --set 'Drawdown/well pressures=14 MPa'");
  EXPECT_EQ(text.exit_code, 2);
  EXPECT_NE(text.output.find("14 MPa"), std::string::npos) << text.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
}
