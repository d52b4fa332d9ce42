// Calibration: the strength analysis against curves with known answers, and `sandbridge
// calibrate` on the small Castlegate case as a user runs it.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include "cli_runner.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bridge/calibrate/calibration.h"
#include "bridge/calibrate/strength_analysis.h"

namespace fs = std::filesystem;
using namespace sandbridge::bridge;

namespace {

using sandbridge::testing::run_cli;
using sandbridge::testing::slurp;
using Result = sandbridge::testing::CliResult;

TEST(StrengthAnalysis, SecantModulusAndPoissonRatioOfAParabolicCurve) {
  // sigma = s0 + E e (1 - e / (2 e_p)) peaks at e_p with a rise E e_p / 2; half of it is reached
  // at e = e_p (1 - 1/sqrt 2), so the secant modulus is E / (4 (1 - 1/sqrt 2)) = 0.8536 E.
  const double E = 10e9, ep = 0.004, s0 = 5e6, nu = 0.21;
  CompressionCurve c;
  c.confining_stress = s0;
  const int n = 20000;
  for (int k = 0; k <= n; ++k) {
    const double e = 1.5 * ep * k / n;
    c.axial_strain.push_back(e);
    c.axial_stress.push_back(s0 + E * e * (1.0 - e / (2.0 * ep)));
    c.lateral_strain.push_back(-nu * e);
  }
  const CurveProperties p = analyse_curve(c);
  ASSERT_TRUE(p.valid);
  // Sampling the parabola misses its top by at most E (h/2)^2 / (2 e_p), h the record spacing.
  const double h = 1.5 * ep / n;
  EXPECT_NEAR(p.peak_axial_stress, s0 + 0.5 * E * ep, E * 0.25 * h * h / (2.0 * ep));
  EXPECT_NEAR(p.peak_strain, ep, 0.5 * h);  // the record nearest to the peak
  EXPECT_NEAR(p.secant_modulus / (E / (4.0 * (1.0 - 1.0 / std::sqrt(2.0)))), 1.0, 1e-6);
  EXPECT_NEAR(p.poisson_ratio, nu, 1e-9);
}

TEST(StrengthAnalysis, LinearCurveGivesEqualSecantAndElasticModuli) {
  const double E = 7e9;
  CompressionCurve c;
  for (int k = 0; k <= 100; ++k) {
    const double e = 1e-5 * k;
    c.axial_strain.push_back(e);
    c.axial_stress.push_back(k <= 60 ? E * e : E * 6e-4 - 1e12 * (e - 6e-4));
    c.lateral_strain.push_back(0.0);
  }
  const CurveProperties p = analyse_curve(c);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.secant_modulus / E, 1.0, 1e-12);
  EXPECT_NEAR(p.elastic_modulus / E, 1.0, 1e-12);
}

TEST(StrengthAnalysis, MohrCoulombFitRecoversCohesionAndFrictionAngle) {
  const double c = 4.3e6, phi = 46.5 * M_PI / 180.0;
  const double k = (1 + std::sin(phi)) / (1 - std::sin(phi));
  std::vector<double> s3 = {0, 5e6, 10e6, 15e6}, s1;
  for (double x : s3)
    s1.push_back(2 * c * std::sqrt(k) + k * x);
  const MohrCoulombFit f = fit_mohr_coulomb(s3, s1);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.cohesion / c, 1.0, 1e-12);
  EXPECT_NEAR(f.friction_angle_degrees, 46.5, 1e-10);
  // With scatter, least squares leaves residuals that sum to zero.
  s1[1] += 2e6;
  s1[2] -= 0.5e6;
  const MohrCoulombFit g = fit_mohr_coulomb(s3, s1);
  double sum = 0.0;
  for (double r : g.residuals)
    sum += r;
  EXPECT_NEAR(sum, 0.0, 1e-9 * s1.back());
  EXPECT_FALSE(fit_mohr_coulomb({0.0, 0.0}, {1e6, 2e6}).valid);
  EXPECT_FALSE(fit_mohr_coulomb({0.0, 1e6}, {2e6, 2.5e6}).valid);  // slope below 1: no phi
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("sandbridge-calibrate-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

const std::string small_case =
    std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/castlegate/castlegate-small.prm";

TEST(CalibrateCommand, SmallCastlegateCaseGivesConsistentMacroProperties) {
  const fs::path out = scratch("small");
  const Result r = run_cli("calibrate " + small_case + " --quiet --output " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("UCS"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("target"), std::string::npos);
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in).at("results");
  const auto& tests = s.at("tests");
  ASSERT_EQ(tests.size(), 3u);
  // The unconfined test has a finite positive peak.
  const double ucs = tests[0].at("peak_axial_stress_Pa").get<double>();
  EXPECT_TRUE(std::isfinite(ucs));
  EXPECT_GT(ucs, 0.0);
  std::vector<double> s3, s1;
  for (const auto& t : tests) {
    ASSERT_TRUE(t.at("valid").get<bool>()) << t.dump();
    EXPECT_TRUE(t.at("confinement_converged").get<bool>()) << t.dump();
    // Confined, the bonded sample is nearly linear below half the peak: the least-squares slope
    // between 10 % and 50 % of the rise and the secant at 50 % agree within 25 %. (Unconfined,
    // this small sample has fewer bonds than grains and crumbles gradually, so that its curve is
    // not linear there; only its peak is asserted.)
    const double secant = t.at("secant_modulus_Pa").get<double>();
    const double elastic = t.at("elastic_modulus_Pa").get<double>();
    std::printf("%s: peak %.4g Pa, secant %.4g Pa, elastic %.4g Pa (ratio %.3f)\n",
                t.at("name").get<std::string>().c_str(), t.at("peak_axial_stress_Pa").get<double>(),
                secant, elastic, elastic / secant);
    EXPECT_GT(secant, 0.0);
    if (t.at("confining_stress_Pa").get<double>() > 0.0) {
      EXPECT_NEAR(elastic / secant, 1.0, 0.25);
    }
    s3.push_back(t.at("confining_stress_Pa").get<double>());
    s1.push_back(t.at("peak_axial_stress_Pa").get<double>());
    EXPECT_TRUE(fs::exists(out / ("stress_strain_" + t.at("name").get<std::string>() + ".csv")));
  }
  // The peak grows with the confinement.
  for (std::size_t k = 1; k < s1.size(); ++k)
    EXPECT_GT(s1[k], s1[k - 1]) << "sigma_3 = " << s3[k];
  // The reported envelope is the least-squares line of the peaks: its residuals sum to zero and
  // c, phi give back the same line.
  const auto& mc = s.at("mohr_coulomb");
  ASSERT_TRUE(mc.at("valid").get<bool>());
  double sum = 0.0;
  for (const auto& res : mc.at("residuals_Pa"))
    sum += res.get<double>();
  EXPECT_NEAR(sum, 0.0, 1e-9 * s1.back());
  const double c = s.at("cohesion_Pa").get<double>();
  const double phi = s.at("friction_angle_deg").get<double>() * M_PI / 180.0;
  const double k = (1 + std::sin(phi)) / (1 - std::sin(phi));
  EXPECT_NEAR(2 * c * std::sqrt(k), mc.at("intercept_Pa").get<double>(), 1e-9 * s1.back());
  EXPECT_NEAR(k, mc.at("slope").get<double>(), 1e-9 * k);
  fs::remove_all(out);
}

TEST(CalibrateCommand, RefusesOtherScenesAndBadConfinements) {
  const fs::path dir = scratch("bad");
  fs::create_directories(dir);
  const std::string other =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/dem-box-consolidation/dem-box-consolidation.prm";
  Result r = run_cli("calibrate " + other + " --output " + (dir / "a").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("'Scene' = 'dem-box-consolidation'"), std::string::npos) << r.output;
  r = run_cli("calibrate " + small_case + " --set \"Calibration/confining stresses=0, 5e6\"" +
              " --output " + (dir / "b").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("Calibration/confining stresses"), std::string::npos) << r.output;
  r = run_cli("calibrate " + small_case + " --set \"Calibration/confining stresses=5e6\"" +
              " --output " + (dir / "c").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "b" / "summary.json"));
  fs::remove_all(dir);
}

TEST(CalibrationTable, PrintsTargetObtainedAndDifference) {
  nlohmann::json results;
  results["comparison"] = {{{"quantity", "UCS"},
                            {"unit", "MPa"},
                            {"scale", 1e6},
                            {"target", 20e6},
                            {"obtained", 22e6},
                            {"relative_difference", 0.1}},
                           {{"quantity", "Young's modulus"},
                            {"unit", "GPa"},
                            {"scale", 1e9},
                            {"target", nullptr},
                            {"obtained", 9e9},
                            {"relative_difference", nullptr}}};
  const std::string t = calibration_table(results);
  EXPECT_NE(t.find("+10.0 %"), std::string::npos) << t;
  EXPECT_NE(t.find("22"), std::string::npos) << t;
  EXPECT_NE(t.find("9"), std::string::npos) << t;
}

}  // namespace
