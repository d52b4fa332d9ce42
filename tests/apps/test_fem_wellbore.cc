// The fem-wellbore scene through the command line (cases/fem-wellbore/fem-wellbore.prm: the
// Table 3.1 cylinder, 60 MPa effective confinement, P_0 = 10 MPa, P_w = 0):
// - the iterative linear solver (FGMRES with the block AMG preconditioner) gives the direct
//   solver's results within 1e-6 relative;
// - transient mode, long after consolidation (50 steps of 1 ms; the slowest pressure mode decays
//   by 1/(1 + dt c pi^2/(R_0 - R_i)^2) ~ 1/5 per step), ends in the steady state: within 1e-6;
// - undrained mode: drilling unloads the wall by sigma_w = sigma_h + P_0 - P_w instantly; the
//   undrained Lame solution of the finite annulus raises the in-plane mean total stress by
//   sigma_w a^2/(b^2 - a^2) everywhere, so away from the wall the pore pressure rises by
//   Skempton's dp = B (1 + nu_u)/3 * 2 sigma_w a^2 / (b^2 - a^2) (plane strain:
//   d sigma_zz = nu_u (d sigma_r + d sigma_theta));
// - a profile angle between the mesh's vertex angles runs on the full annulus (its last point
//   inside the mesh) and is refused on the quarter annulus;
// - a time step of 0 is refused, naming the parameter;
// - Mohr-Coulomb (cases/fem-wellbore/fem-wellbore-mohr-coulomb.prm): the plastic radius against
//   Risnes with the same flow, and Newton's iteration count against the fixed point's 276; the
//   hard case (two refinements, R_0 = 50 R_i, c = 2 MPa, phi = 55 deg) converges.
// (sandbridge does not initialise MPI in main, so the scene is not run under mpirun here.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "fem/parameters.h"

namespace fs = std::filesystem;

using sandbridge::testing::run_cli;

namespace {

std::string case_file(const std::string& name = "fem-wellbore") {
  return std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/fem-wellbore/" + name + ".prm";
}

/// Runs the case with extra --set options; returns summary.json's results.
nlohmann::json run_case(const std::string& name, const std::string& sets,
                        const std::string& file = case_file()) {
  const fs::path dir = fs::temp_directory_path() /
                       ("sandbridge-fem-wellbore-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto r = run_cli("run " + file + " --quiet --output " + dir.string() +
                         " --set 'FEM wellbore/Write VTU=false' " + sets);
  EXPECT_EQ(r.exit_code, 0) << name << ": " << r.output;
  std::ifstream in(dir / "summary.json");
  nlohmann::json results;
  if (in.good()) {
    results = nlohmann::json::parse(in)["results"];
  }
  fs::remove_all(dir);
  return results;
}

double relative(const nlohmann::json& a, const nlohmann::json& b, const char* key) {
  const double x = a.at(key).get<double>(), y = b.at(key).get<double>();
  return std::abs(x - y) / std::abs(y);
}

}  // namespace

TEST(FemWellbore, IterativeSolverAndLateTransientGiveTheDirectSteadyState) {
  const auto direct = run_case("direct", "");
  const auto iterative = run_case("iterative", "--set 'FEM wellbore/Linear solver=iterative'");
  const auto transient =
      run_case("transient",
               "--set 'FEM wellbore/Mode=transient' --set 'FEM wellbore/Time step=1e-3' "
               "--set 'FEM wellbore/Number of time steps=50'");
  ASSERT_FALSE(direct.is_null());
  ASSERT_FALSE(iterative.is_null());
  ASSERT_FALSE(transient.is_null());
  EXPECT_EQ(direct["linear_solver"], "direct");
  EXPECT_EQ(iterative["linear_solver"], "iterative");
  EXPECT_GT(iterative["linear_iterations"].get<int>(), 0);
  EXPECT_EQ(transient["mode"], "transient");
  EXPECT_NEAR(transient["time_s"].get<double>(), 0.05, 1e-12);
  for (const char* key : {"wall_sigma_theta_Pa", "mid_radius_pressure_Pa", "flow_rate_m3_per_s"}) {
    EXPECT_LT(relative(iterative, direct, key), 1e-6) << key;
    EXPECT_LT(relative(transient, direct, key), 1e-6) << key;
  }
  // The drained closed form is compared in steady mode only.
  EXPECT_TRUE(direct.contains("max_error_vs_elastic_closed_form_rel"));
  EXPECT_FALSE(transient.contains("max_error_vs_elastic_closed_form_rel"));
}

TEST(FemWellbore, UndrainedDrillingRaisesThePorePressureBySkemptonsRatio) {
  // Tolerance: 2.5 % of the rise. The error is first order in the cell size, from the wall
  // nodes' jump to P_w: 2.4 %, 1.2 %, 0.62 %, 0.31 % with 0, 1 (the case), 2, 3 refinements.
  const auto undrained = run_case("undrained", "--set 'FEM wellbore/Mode=undrained'");
  ASSERT_FALSE(undrained.is_null());
  EXPECT_EQ(undrained["mode"], "undrained");
  EXPECT_FALSE(undrained.contains("flow_rate_m3_per_s"));
  // Table 3.1 rock as the case gives it to the FEM (alpha = 1, M from K_f and the porosity).
  sandbridge::fem::MaterialParameters m;
  m.youngs_modulus = 6e9;
  m.poisson_ratio = 0.2;
  m.biot_coefficient = 1.0;
  m.biot_modulus = 0.0;
  m.fluid_bulk_modulus = 2.2e9;
  m.porosity = 0.25;
  const double a = 0.008, b = 0.08, p0 = 10e6, sigma_h = 60e6, p_w = 0.0;
  const double sigma_w = sigma_h + p0 - p_w;  // unloading of the wall's total radial stress
  const double rise = m.skempton_b() * (1.0 + m.undrained_poisson_ratio()) / 3.0 * 2.0 * sigma_w *
                      a * a / (b * b - a * a);
  const double p = undrained["mid_radius_pressure_Pa"].get<double>();
  std::printf("undrained: p(sqrt(a b)) - P_0 = %.6e Pa, closed form %.6e Pa\n", p - p0, rise);
  EXPECT_NEAR(p - p0, rise, 0.025 * rise);
}

TEST(FemWellbore, AProfileBetweenTheMeshVerticesReachesTheOuterBoundary) {
  // Profiles at 10 and 100 degrees on the full annulus: the outer circle of the Q2-mapped mesh
  // lies slightly inside R_0 between its vertices, and the last profile point must lie inside
  // it. On the quarter annulus the second profile would leave the mesh: refused.
  const auto r = run_case(
      "angle", "--set 'FEM wellbore/Geometry=annulus' --set 'FEM wellbore/Profile angle=10'");
  ASSERT_FALSE(r.is_null());
  EXPECT_TRUE(r.contains("wall_sigma_theta_Pa"));
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-fem-wellbore-quarter-" + std::to_string(::getpid()));
  const auto quarter = run_cli("run " + case_file() + " --quiet --output " + dir.string() +
                               " --set 'FEM wellbore/Profile angle=10'");
  EXPECT_EQ(quarter.exit_code, 2) << quarter.output;
  EXPECT_NE(quarter.output.find("FEM wellbore/Profile angle"), std::string::npos) << quarter.output;
  fs::remove_all(dir);
}

TEST(FemWellbore, ANonPositiveTimeStepIsRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-fem-wellbore-bad-" + std::to_string(::getpid()));
  const auto r = run_cli("run " + case_file() + " --quiet --output " + dir.string() +
                         " --set 'FEM wellbore/Mode=transient' --set 'FEM wellbore/Time step=0'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("FEM wellbore/Time step"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
}

TEST(FemWellbore, MohrCoulombNewtonMatchesRisnesInFewIterations) {
  // Plastic radius (the outermost quadrature point with plastic strain) against Risnes with the
  // same flow: within 3 %, about one spacing of the radial Gauss points at r = 11 mm (the cells
  // there grow by 10^(1/32) = 7.5 % per cell, three points each). The fixed-point iteration took
  // 276 iterations on this case; Newton needs at most 3 per load step (8 steps, 19 measured).
  const auto mc = run_case("mohr-coulomb", "", case_file("fem-wellbore-mohr-coulomb"));
  ASSERT_FALSE(mc.is_null());
  EXPECT_EQ(mc["nonlinear_solver"], "Newton");
  EXPECT_EQ(mc["load_step_cuts"].get<int>(), 0);
  EXPECT_LE(mc["nonlinear_iterations"].get<int>(), 24);
  EXPECT_NEAR(
      mc["fem_plastic_radius_m"].get<double>() / mc["risnes_plastic_radius_m"].get<double>(), 1.0,
      0.03);
}

TEST(FemWellbore, MohrCoulombHardCaseConverges) {
  // Two global refinements (18915 dofs), R_0 = 50 R_i, c = 2 MPa, phi = 55 deg, 8 load steps: the
  // fixed point exceeded its 2000 iterations here. Newton converges; the plastic radius within 3 %
  // of Risnes (the Gauss point spacing at R_c is half the case's).
  const auto hard = run_case("mohr-coulomb-hard",
                             "--set 'FEM wellbore/Global refinements=2' "
                             "--set 'Wellbore geometry/Outer radius=0.4' "
                             "--set 'Rock/Cohesion=2e6' --set 'Rock/Friction angle=55'",
                             case_file("fem-wellbore-mohr-coulomb"));
  ASSERT_FALSE(hard.is_null());
  EXPECT_EQ(hard["n_dofs"].get<int>(), 18915);
  EXPECT_LE(hard["nonlinear_iterations"].get<int>(), 40);
  EXPECT_NEAR(
      hard["fem_plastic_radius_m"].get<double>() / hard["risnes_plastic_radius_m"].get<double>(),
      1.0, 0.03);
}
