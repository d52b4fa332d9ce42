// The spf-sanding scene through the command line, on the small thick-walled cylinder at a far-
// field stress it carries (2 MPa) and a gentle flow (P0 = 0.5 MPa): whatever the material,
// the measured hoop stresses must balance the wall loads (half-ring equilibrium, total stresses
// with the pore pressure), and every grain must be accounted for (in the sample, drilled,
// produced).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli_runner.h"
#include "tests/seed_statistics.h"

namespace fs = std::filesystem;

using sandbridge::testing::mean_spread;
using sandbridge::testing::means_agree;
using sandbridge::testing::MeanSpread;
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

// The small cylinder, dry, verified over seeds rather than on one realization. At the thesis's
// 60 MPa this 20 mm cylinder (about 8 grains of wall) is at its collapse load: about half of the
// samples break out, which ones decided by round-off (seed, thread count, contact loop alike;
// cases/twc-risnes/README.md). At 40 MPa all 16 of 8 seeds x 1 and 2 threads stood, so the
// verification runs there, over 5 seeds on one thread and on two:
// - every sample stands (dry equilibrium reached);
// - half-ring equilibrium of the measured hoop stresses, a conservation law, within 5 % on the
//   mean over seeds;
// - the plastic radius (sigma_theta peak) against Risnes (Eq. 3.24-3.28) for the material the
//   DEM simulates, its calibrated strength c = 1.57 MPa, phi = 44 deg (sandbridge calibrate,
//   cases/castlegate/README.md; Table 3.1's Castlegate strength, which this micro-parameter set
//   does not reach, gives R_c 10.2 mm against 13.9 mm measured), within 25 % on the mean; the
//   spread of the 8-seed study was 9 % (one standard deviation);
// - one and two threads give the same physics: their mean plastic radii differ by less than
//   three standard errors of the difference.
struct DrySample {
  bool stood = false;
  double balance = 0.0, plastic_radius = 0.0, risnes_radius = 0.0, elastic_error = 0.0;
};

DrySample run_dry_sample(int seed, int threads) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-sanding40-" + std::to_string(::getpid()) + "-" +
                                   std::to_string(seed) + "-" + std::to_string(threads));
  fs::remove_all(dir);
  const std::string case_file =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/twc-risnes/twc-risnes-small.prm";
  const std::string s = std::to_string(seed), t = std::to_string(threads);
  const int code =
      run_cli("run " + case_file + " --quiet --output " + dir.string() +
              " --set 'Sanding test/flow=false' --set 'Sanding test/Sigma H=40e6'"
              " --set 'Sanding test/Sigma h=40e6' --set 'Sanding test/axial stress=40e6'"
              " --set 'Analytic reference/Cohesion=1.57e6'"
              " --set 'Analytic reference/Friction angle=44'"
              " --set 'Packing/seed=" +
              s + "' --set 'Bonding/seed=" + s + "'" + " --set 'Sanding test/threads=" + t + "'")
          .exit_code;
  DrySample out;
  EXPECT_EQ(code, 0) << "seed " << seed << ", " << threads << " thread(s)";
  std::ifstream in(dir / "summary.json");
  if (code != 0 || !in)
    return out;
  const nlohmann::json r = nlohmann::json::parse(in)["results"]["dry"];
  out.stood = r["equilibrium_converged"].get<bool>();
  out.balance = r["hoop_force_balance_relative_error"].get<double>();
  out.plastic_radius = r["plastic_radius_dem_m"].get<double>();
  out.risnes_radius = r["plastic_radius_risnes_m"].get<double>();
  out.elastic_error = r["elastic_sigma_theta_mean_relative_error"].get<double>();
  fs::remove_all(dir);
  return out;
}

TEST(SpfSanding, SmallThickWalledCylinderAt40MPaFollowsRisnesOverSeedsOnOneAndTwoThreads) {
  constexpr int kSeeds = 5;
  std::vector<DrySample> one(kSeeds), two(kSeeds);
  // The one-thread runs two at a time (two processes), the two-thread runs one at a time.
  for (int seed = 1; seed <= kSeeds; seed += 2) {
    auto first = std::async(std::launch::async, run_dry_sample, seed, 1);
    if (seed + 1 <= kSeeds)
      one[static_cast<std::size_t>(seed)] = run_dry_sample(seed + 1, 1);
    one[static_cast<std::size_t>(seed - 1)] = first.get();
  }
  for (int seed = 1; seed <= kSeeds; ++seed)
    two[static_cast<std::size_t>(seed - 1)] = run_dry_sample(seed, 2);

  std::vector<double> radius[2], balance[2], elastic[2];
  double risnes = 0.0;
  for (int k = 0; k < 2; ++k)
    for (const DrySample& d : k == 0 ? one : two) {
      EXPECT_TRUE(d.stood);
      radius[k].push_back(d.plastic_radius);
      balance[k].push_back(d.balance);
      elastic[k].push_back(d.elastic_error);
      risnes = d.risnes_radius;
    }
  for (int k = 0; k < 2; ++k) {
    const MeanSpread r = mean_spread(radius[k]), b = mean_spread(balance[k]),
                     e = mean_spread(elastic[k]);
    std::printf(
        "%d thread(s), %d seeds: plastic radius %.2f +- %.2f mm (Risnes %.2f mm, %+.1f %%), "
        "half-ring balance %.2f +- %.2f %%, elastic sigma_theta error %.1f +- %.1f %%\n",
        k + 1, kSeeds, 1e3 * r.mean, 1e3 * r.sd, 1e3 * risnes, 100.0 * (r.mean / risnes - 1.0),
        100.0 * b.mean, 100.0 * b.sd, 100.0 * e.mean, 100.0 * e.sd);
    EXPECT_LT(b.mean, 0.05);
    EXPECT_NEAR(r.mean, risnes, 0.25 * risnes);
  }
  EXPECT_TRUE(means_agree(radius[0], radius[1]))
      << "one and two threads differ beyond their spread";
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
