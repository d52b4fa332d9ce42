// Mohr-Coulomb perfect plasticity: the return mapping kernel on its own, and the plastic radius
// around a well without flow against Duncan-Fama (see VERIFICATION.md) within 5 %.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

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

}  // namespace
}  // namespace sandbridge::fem
