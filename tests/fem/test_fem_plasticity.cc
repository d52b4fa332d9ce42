// Mohr-Coulomb perfect plasticity: the return mapping kernel on its own, and the plastic radius
// around a well without flow against Duncan-Fama (see VERIFICATION.md) within 5 %.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "fem/analytic/closed_forms.h"
#include "fem/biot_solver.h"
#include "fem/material/mohr_coulomb.h"
#include "tests/fem/fem_test_util.h"

namespace sandbridge::fem {
namespace {

using namespace testing;

MohrCoulombProperties castlegate() {
  MohrCoulombProperties m;
  m.bulk_modulus = 6e9 / (3 * (1 - 0.4));
  m.shear_modulus = 6e9 / 2.4;
  m.cohesion = 4.3e6;
  m.friction_angle = 46.5 * M_PI / 180;
  m.dilation_angle = 10.0 * M_PI / 180;
  return m;
}

TEST(FemMohrCoulomb, ReturnLandsOnTheYieldSurface) {
  const auto m = castlegate();
  bool plastic = false;
  // Elastic: isotropic compression stays.
  const Voigt iso{{-10e6, -10e6, -10e6, 0, 0, 0}};
  const auto s0 = mohr_coulomb_return(iso, m, plastic);
  EXPECT_FALSE(plastic);
  EXPECT_EQ(s0, iso);
  // Main plane, edges and apex: every return is admissible (f ~ 0) and leaves elastic input alone.
  const Voigt trials[] = {{{-100e6, -5e6, -40e6, 3e6, 0, 0}},
                          {{-100e6, -100e6, -5e6, 0, 0, 0}},
                          {{-100e6, -5e6, -5e6, 0, 0, 0}},
                          {{20e6, 15e6, 10e6, 1e6, 2e6, 0}},
                          {{-60e6, 2e6, -30e6, 10e6, 5e6, -4e6}}};
  for (const auto& t : trials) {
    ASSERT_GT(mohr_coulomb_yield(t, m), 0.0);
    const auto s = mohr_coulomb_return(t, m, plastic);
    EXPECT_TRUE(plastic);
    EXPECT_NEAR(mohr_coulomb_yield(s, m) / m.cohesion, 0.0, 1e-9);
  }
}

/// Largest |numerical - analytical| over the 36 entries of d return / d trial, the numerical one
/// by central differences of step h on each trial entry (shear entries varied in pairs, as the
/// VoigtMatrix convention says).
double tangent_error(const Voigt& trial, const MohrCoulombProperties& m, double h,
                     MohrCoulombReturnType& type) {
  const MohrCoulombResult r = mohr_coulomb_return_with_tangent(trial, m);
  type = r.type;
  double worst = 0.0;
  for (int l = 0; l < 6; ++l) {
    Voigt plus = trial, minus = trial;
    plus[l] += h;
    minus[l] -= h;
    const MohrCoulombResult rp = mohr_coulomb_return_with_tangent(plus, m);
    const MohrCoulombResult rm = mohr_coulomb_return_with_tangent(minus, m);
    EXPECT_EQ(rp.type, r.type) << "step " << l << " crosses a return boundary";
    EXPECT_EQ(rm.type, r.type) << "step " << l << " crosses a return boundary";
    for (int k = 0; k < 6; ++k) {
      const double numerical = (rp.stress[k] - rm.stress[k]) / (2.0 * h);
      worst = std::max(worst, std::abs(numerical - r.dstress_dtrial[k][l]));
    }
  }
  return worst;
}

TEST(FemMohrCoulomb, ReturnTangentMatchesCentralDifferences) {
  // The derivative of the return map (MC2, MC4, MC5 with MC6 in mohr_coulomb.cc) against central
  // differences with a step of 1 kPa on trial stresses of 10-100 MPa with distinct principal
  // stresses and shear in all planes. The entries are O(1); the differences are exact up to
  // O(h^2) curvature of the eigenvectors (~1e-9 here) and rounding (1e-16 * 1e8 / 1e3 = 1e-11):
  // tolerance 1e-6. Associated (psi = phi) and non-associated (psi = 10 deg) flow.
  for (const double psi : {10.0, 46.5}) {
    auto m = castlegate();
    m.dilation_angle = psi * M_PI / 180;
    const std::pair<Voigt, MohrCoulombReturnType> cases[] = {
        {{{-80e6, -2e6, -30e6, 4e6, 2e6, -1e6}}, MohrCoulombReturnType::plane},
        {{{-100e6, -5e6, -40e6, 3e6, 0, 0}}, MohrCoulombReturnType::plane},
        {{{-200e6, -5e6, -199.5e6, 0.3e6, 0.4e6, 0.5e6}}, MohrCoulombReturnType::edge_s2_s3},
        {{{-100e6, -6e6, -5e6, 1e6, 0.5e6, 0.2e6}}, MohrCoulombReturnType::edge_s1_s2},
        {{{20e6, 15e6, 10e6, 1e6, 2e6, 0.5e6}}, MohrCoulombReturnType::apex},
        {{{-20e6, -30e6, -25e6, 1e6, 0.5e6, 0.2e6}}, MohrCoulombReturnType::elastic}};
    for (const auto& [trial, expected] : cases) {
      MohrCoulombReturnType type{};
      const double error = tangent_error(trial, m, 1e3, type);
      EXPECT_EQ(type, expected) << "psi " << psi << ", trial xx " << trial[0];
      EXPECT_LT(error, 1e-6) << "psi " << psi << ", trial xx " << trial[0];
    }
  }
}

TEST(FemMohrCoulomb, AlgorithmicTangentIsTheStrainDerivativeOfTheStress) {
  // D = (d sigma / d trial) C against central differences of sigma(trial_0 + C eps) in the strain,
  // step 1e-7 (0.2-1 kPa of stress), for a plane and an edge return; tolerance 1e-6 of 2G.
  const auto m = castlegate();
  const double g = m.shear_modulus, lambda = m.bulk_modulus - 2.0 / 3.0 * g;
  auto stress_at = [&](const Voigt& trial0, const Voigt& eps) {
    const double tr = eps[0] + eps[1] + eps[2];
    Voigt t = trial0;
    for (int k = 0; k < 6; ++k) {
      t[k] += 2.0 * g * eps[k] + (k < 3 ? lambda * tr : 0.0);
    }
    return mohr_coulomb_return_with_tangent(t, m).stress;
  };
  for (const Voigt& trial0 : {Voigt{{-60e6, -8e6, -30e6, 4e6, 2e6, -1e6}},
                              Voigt{{-100e6, -100e6, -5e6, 2e6, 1e6, 0.5e6}}}) {
    const auto r = mohr_coulomb_return_with_tangent(trial0, m);
    const VoigtMatrix d = mohr_coulomb_algorithmic_tangent(r.dstress_dtrial, lambda, g);
    const double h = 1e-7;
    double worst = 0.0;
    for (int l = 0; l < 6; ++l) {
      Voigt e{};
      e[l] = h;
      const Voigt sp = stress_at(trial0, e);
      e[l] = -h;
      const Voigt sm = stress_at(trial0, e);
      for (int k = 0; k < 6; ++k) {
        worst = std::max(worst, std::abs((sp[k] - sm[k]) / (2.0 * h) - d[k][l]));
      }
    }
    EXPECT_LT(worst, 1e-6 * 2.0 * g) << "trial xx " << trial0[0];
  }
}

TEST(FemMohrCoulomb, PlasticRadiusAgainstDuncanFama) {
  // Thesis Table 3.1 rock (c = 4.3 MPa, phi = 46.5 deg, nu = 0.2), sigma = 60 MPa, p_w = 0, no
  // flow, R_0 = 20 R_w (nearly infinite). Drilling is applied in 6 load steps of the wall stress.
  // Plastic radius: outermost quadrature point with plastic strain; tolerance 5 %.
  const double rw = 0.008, sigma = 60e6;
  auto p = quarter_annulus(rw, 20 * rw, 48, 4, 0, Element::taylor_hood);
  p.material.plasticity = true;
  p.material.cohesion = 4.3e6;
  p.material.friction_angle = 46.5;
  p.material.dilation_angle = 0.0;
  p.initial.sigma_H = p.initial.sigma_h = p.initial.sigma_v = sigma;
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0)};
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<BiotSolver<2>> solver;
  unsigned int iterations = 0;
  const int n_steps = 6;
  for (int step = 1; step <= n_steps; ++step) {
    p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress,
                                  sigma * (1.0 - double(step) / n_steps)),
                             mech(BoundaryId::outer, MechanicalType::in_situ),
                             mech(BoundaryId::symmetry_x, MechanicalType::roller),
                             mech(BoundaryId::symmetry_y, MechanicalType::roller)};
    if (!solver) {
      solver = std::make_unique<BiotSolver<2>>(p);
    } else {
      solver->set_boundary_conditions(p.boundary);
    }
    solver->solve_steady();
    iterations += solver->last_nonlinear_iterations();
  }
  std::vector<std::array<double, 3>> pts;
  std::vector<double> eps_p;
  solver->plastic_points(pts, eps_p);
  double rc = rw;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (eps_p[i] > 1e-7) {
      rc = std::max(rc, std::hypot(pts[i][0], pts[i][1]));
    }
  }
  const double exact =
      analytic::duncan_fama_plastic_radius(rw, sigma, 0.0, 4.3e6, 46.5 * M_PI / 180);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("Duncan-Fama: FEM R_c = %.4f mm (exact %.4f mm), %u iterations, %.2f s\n", rc * 1e3,
              exact * 1e3, iterations, seconds);
  EXPECT_NEAR(rc / exact, 1.0, 0.05);
}

/// The Duncan-Fama wellbore of PlasticRadiusAgainstDuncanFama (no flow, R_0 = 20 R_w), 60 MPa
/// isotropic, the wall unloaded to p_w = 0 along load level s in [0, 1].
BiotParameters duncan_fama_wellbore() {
  auto p = quarter_annulus(0.008, 20 * 0.008, 48, 4, 0, Element::taylor_hood);
  p.material.plasticity = true;
  p.material.cohesion = 4.3e6;
  p.material.friction_angle = 46.5;
  p.material.dilation_angle = 0.0;
  p.initial.sigma_H = p.initial.sigma_h = p.initial.sigma_v = 60e6;
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0)};
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, 60e6),
                           mech(BoundaryId::outer, MechanicalType::in_situ),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  return p;
}

BoundaryConditions wall_unloaded_to(const BiotParameters& p, double s) {
  BoundaryConditions bc = p.boundary;
  bc.mechanical[0].value = 60e6 * (1.0 - s);
  return bc;
}

double plastic_radius(const BiotSolver<2>& solver) {
  std::vector<std::array<double, 3>> pts;
  std::vector<double> eps_p;
  solver.plastic_points(pts, eps_p);
  double rc = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (eps_p[i] > 1e-7) {
      rc = std::max(rc, std::hypot(pts[i][0], pts[i][1]));
    }
  }
  return rc;
}

TEST(FemMohrCoulomb, NewtonConvergesQuadraticallyToTheFixedPointSolution) {
  // The same 6 load steps with Newton (default) and with the fixed-point iteration: the two
  // solve the same discrete equations, so the wall displacement agrees within the fixed point's
  // tolerance (1e-8 relative change, a few 1e-7 of u after its linear convergence: 1e-5 allowed).
  // Newton: every step within 12 iterations (the fixed point takes 30-50 per step here), and the
  // last iteration of every step reduces the residual by at least 1e3 while the one before by
  // at least 10: a contraction that improves, not the fixed point's constant rate.
  auto run = [](NonlinearSolver method, std::vector<std::vector<double>>& residuals,
                unsigned int& iterations) {
    auto p = duncan_fama_wellbore();
    p.solver.nonlinear_solver = method;
    p.solver.max_nonlinear_iterations = 2000;
    BiotSolver<2> solver(p);
    iterations = 0;
    for (int step = 1; step <= 6; ++step) {
      solver.set_boundary_conditions(wall_unloaded_to(p, step / 6.0));
      solver.solve_steady();
      iterations += solver.last_nonlinear_iterations();
      residuals.push_back(solver.last_nonlinear_residuals());
    }
    return solver.evaluate({{0.008 * (1 + 1e-9), 0.0, 0.0}})[0].displacement[0];
  };
  std::vector<std::vector<double>> newton_residuals, fixed_residuals;
  unsigned int newton_iterations = 0, fixed_iterations = 0;
  const double u_newton = run(NonlinearSolver::newton, newton_residuals, newton_iterations);
  const double u_fixed = run(NonlinearSolver::fixed_point, fixed_residuals, fixed_iterations);
  std::printf("wall u_r: Newton %.9e m (%u iterations), fixed point %.9e m (%u iterations)\n",
              u_newton, newton_iterations, u_fixed, fixed_iterations);
  EXPECT_NEAR(u_newton / u_fixed, 1.0, 1e-5);
  unsigned int plastic_steps = 0;
  for (std::size_t step = 0; step < newton_residuals.size(); ++step) {
    const auto& r = newton_residuals[step];
    std::printf("step %zu residuals:", step + 1);
    for (const double v : r) {
      std::printf(" %.3e", v);
    }
    std::printf("\n");
    EXPECT_LE(r.size() - 1, 12u) << "step " << step + 1;
    if (r.size() < 3) {
      continue;  // an elastic step: one linear solve
    }
    ++plastic_steps;
    const std::size_t n = r.size();
    EXPECT_LT(r[n - 1] / r[n - 2], 1e-3) << "step " << step + 1;
    EXPECT_LT(r[n - 2] / r[n - 3], 1e-1) << "step " << step + 1;
  }
  EXPECT_EQ(plastic_steps, 2u);
  EXPECT_LT(newton_iterations * 3, fixed_iterations);
}

TEST(FemMohrCoulomb, AFailedIncrementIsHalvedAndTheLoadingCompletes) {
  // The whole unloading as one increment takes 6 Newton iterations (residual 2.4e3, 1.5e-2,
  // 2.2e-8 N/m in the last three); with a cap of 5 it fails, and solve_load_path halves it until
  // increments converge, grows them back, and ends at the final loading: the plastic radius
  // against Duncan-Fama within 5 % as in PlasticRadiusAgainstDuncanFama.
  auto p = duncan_fama_wellbore();
  p.solver.max_nonlinear_iterations = 5;
  BiotSolver<2> solver(p);
  const auto stats =
      solver.solve_load_path([&](double s) { return wall_unloaded_to(p, s); }, 1, false);
  std::printf("cut loading: %u increments, %u cuts, smallest %.4f of the step, %u iterations\n",
              stats.increments, stats.cuts, stats.smallest_increment, stats.nonlinear_iterations);
  EXPECT_GE(stats.cuts, 1u);
  EXPECT_LT(stats.smallest_increment, 1.0);
  EXPECT_NEAR(solver.parameters().boundary.mechanical[0].value, 0.0, 1e-6);
  const double exact =
      analytic::duncan_fama_plastic_radius(0.008, 60e6, 0.0, 4.3e6, 46.5 * M_PI / 180);
  EXPECT_NEAR(plastic_radius(solver) / exact, 1.0, 0.05);
}

TEST(FemMohrCoulomb, ALoadingThatCannotBeCutFurtherNamesTheLoadLevel) {
  // One Newton iteration per increment, increments cut to a quarter of the load step at most,
  // two load steps. The wall stays elastic while 2 sigma - p_w - q p_w < C_0 (q = 6.28,
  // C_0 = 21.6 MPa), p_w > 13.5 MPa, i.e. up to load level 0.775: the increments to 0.5 and, after
  // a cut, to 0.75 are linear and converge in one iteration; the plastic one from 0.75 cannot.
  // The error names the level reached and the parameters.
  auto p = duncan_fama_wellbore();
  p.solver.max_nonlinear_iterations = 1;
  p.solver.min_load_step_fraction = 0.25;
  BiotSolver<2> solver(p);
  try {
    solver.solve_load_path([&](double s) { return wall_unloaded_to(p, s); }, 2, false);
    FAIL() << "the loading should have stopped";
  } catch (const NonlinearSolveError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("stops at load level 0.75 "), std::string::npos) << what;
    EXPECT_NE(what.find("Minimum load step fraction = 0.25"), std::string::npos) << what;
    EXPECT_NE(what.find("Maximum nonlinear iterations"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace sandbridge::fem
