// The spf-sanding scene through the command line, on the small thick-walled cylinder at a far-
// field stress it carries (2 MPa) and a gentle flow (P0 = 0.5 MPa): whatever the material,
// the measured hoop stresses must balance the wall loads (half-ring equilibrium, total stresses
// with the pore pressure), and every grain must be accounted for (in the sample, drilled,
// produced).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace fs = std::filesystem;

using sandbridge::testing::run_cli;

TEST(SpfSanding, SmallThickWalledCylinderBalancesItsWallLoadsAndCountsEveryGrain) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-sanding-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string case_file =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/twc-risnes/twc-risnes-small.prm";
  const int code = run_cli("run " + case_file + " --quiet --output " + dir.string() +
                           " --set 'Sanding test/Sigma H=2e6' --set 'Sanding test/Sigma h=2e6'"
                           " --set 'Sanding test/axial stress=2e6'"
                           " --set 'SPF/Darcy flow/outer pressure=0.5e6'"
                           " --set 'SPF/Coupling cycle/maximum iterations=3'")
                       .exit_code;
  ASSERT_EQ(code, 0);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  const nlohmann::json& r = summary["results"];

  EXPECT_TRUE(r["consolidation_converged"].get<bool>());
  EXPECT_TRUE(r["dry"]["equilibrium_converged"].get<bool>());
  // Half-ring equilibrium: integral of sigma_theta dr = sigma_r(R_0) R_0 - sigma_r(R_i) R_i.
  // The rings average over 2 mm, a couple of grains; 5 % allows for that.
  EXPECT_LT(r["dry"]["hoop_force_balance_relative_error"].get<double>(), 0.05);
  EXPECT_LT(r["with_flow"]["hoop_force_balance_relative_error"].get<double>(), 0.05);
  // Every grain is somewhere: in the sample, drilled out, or produced.
  EXPECT_EQ(r["grains"].get<long>(), r["grains_remaining"].get<long>() +
                                         r["drilled_grains"].get<long>() +
                                         r["produced_grains"].get<long>());
  for (const char* f : {"profile_dry.csv", "profile_flow.csv", "breakout_dry_tension.csv",
                        "sand_production.csv", "spf_iterations.csv", "particles/particles.xdmf"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  fs::remove_all(dir);
}

// The small variant at the thesis's load (60 MPa, dry; section 3.3.3): the sigma_theta profile of
// the elastic zone against Risnes (Eq. 3.27-3.28) and the plastic radius, the sigma_theta peak,
// against the Risnes R_c. The rings are 2 mm wide, one or two grains; the verification tolerances
// are 10 % on the elastic profile (its mean over the rings) and 25 % on the plastic radius.
TEST(SpfSanding, SmallThickWalledCylinderAt60MPaFollowsRisnes) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-sanding60-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string case_file =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/twc-risnes/twc-risnes-small.prm";
  ASSERT_EQ(run_cli("run " + case_file + " --quiet --output " + dir.string() +
                    " --set 'Sanding test/flow=false'")
                .exit_code,
            0);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json r = nlohmann::json::parse(in)["results"]["dry"];
  EXPECT_TRUE(r["equilibrium_converged"].get<bool>());
  EXPECT_LT(r["hoop_force_balance_relative_error"].get<double>(), 0.05);
  EXPECT_LT(r["elastic_sigma_theta_mean_relative_error"].get<double>(), 0.10);
  const double rc_dem = r["plastic_radius_dem_m"].get<double>();
  const double rc_risnes = r["plastic_radius_risnes_m"].get<double>();
  EXPECT_NEAR(rc_dem, rc_risnes, 0.25 * rc_risnes);
  fs::remove_all(dir);
}

// A run that fails late, here when the flow grid's measurement spheres are found to hold fewer
// grains than asked (only known once the sample is drilled), still writes summary.json: the
// failure, the phase it happened in, and the dry state measured before it.
TEST(SpfSanding, ALateFailureWritesTheSummaryWithTheErrorAndWhatWasMeasured) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-sanding-late-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string case_file =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/twc-risnes/twc-risnes-small.prm";
  const auto result = run_cli("run " + case_file + " --quiet --output " + dir.string() +
                              " --set 'Sanding test/Sigma H=2e6' --set 'Sanding test/Sigma h=2e6'"
                              " --set 'Sanding test/axial stress=2e6'"
                              " --set 'SPF/Permeability update/minimum particles=100000'");
  EXPECT_EQ(result.exit_code, 2);  // the input cannot work: a parameter is named
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "log.txt"));
  std::ifstream in(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["status"], "failed");
  EXPECT_NE(summary["error"].get<std::string>().find("minimum particles"), std::string::npos);
  EXPECT_NE(summary["failed_in_phase"].get<std::string>().find("SPF initialisation"),
            std::string::npos);
  const nlohmann::json& r = summary["results"];
  EXPECT_TRUE(r["dry"]["equilibrium_converged"].get<bool>());
  EXPECT_GT(r["drilled_grains"].get<long>(), 0);
  EXPECT_TRUE(summary["timings"].contains("drilling and dry equilibrium"));
  // A failed run may be resumed (it wrote no checkpoint here, which --resume says).
  const auto resumed = run_cli("run --resume " + dir.string() + " --quiet");
  EXPECT_EQ(resumed.exit_code, 2);
  EXPECT_NE(resumed.output.find("no checkpoint"), std::string::npos) << resumed.output;
  fs::remove_all(dir);
}
