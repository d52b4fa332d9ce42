// Steady radial Darcy flow (logarithmic profile, thesis Eq. 3.26 rate) and the drained elastic
// annulus with radial flow against Risnes et al. (1982), thesis Eq. 3.27-3.28 with R_c = R_i.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fem/analytic/closed_forms.h"
#include "fem/biot_solver.h"
#include "tests/fem/fem_test_util.h"

namespace sandbridge::fem {
namespace {

using namespace testing;

// Thesis Table 3.1: R_i = 8 mm, R_o = 80 mm, h = 15 mm, k = 0.6 D, mu = 1 cP, nu = 0.2.
constexpr double kRi = 0.008, kRo = 0.08, kH = 0.015;
constexpr double kPw = 0.0, kPo = 10.0e6, kSigma = 70.0e6;

BiotParameters radial_flow_problem(unsigned int refinements) {
  auto p = quarter_annulus(kRi, kRo, 8, 4, refinements, Element::taylor_hood);
  p.initial.sigma_H = kSigma;
  p.initial.sigma_h = kSigma;
  p.initial.sigma_v = kSigma;
  p.initial.pore_pressure = kPo;
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, kPw),
                           mech(BoundaryId::outer, MechanicalType::in_situ),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, kPw),
                          hyd(BoundaryId::outer, HydraulicType::pressure, kPo)};
  return p;
}

TEST(FemFlow, SteadyRadialDarcyProfileAndRate) {
  // Tolerances: pressure within 0.1 % of P_o at 6 radii; rate within 0.5 % of Eq. 3.26.
  BiotSolver<2> solver(radial_flow_problem(2));
  solver.solve_steady();
  const auto& m = solver.parameters().material;
  double max_err = 0.0;
  for (const double r : {0.0085, 0.01, 0.015, 0.025, 0.05, 0.075}) {
    const auto s = solver.evaluate({{r * std::cos(0.6), r * std::sin(0.6), 0.0}});
    max_err = std::max(
        max_err, std::abs(s[0].pressure - analytic::radial_darcy_pressure(r, kRi, kRo, kPw, kPo)));
  }
  // Quarter annulus, per unit thickness: total rate into the well = 4 h * flux out of the rock.
  const double rate = 4.0 * kH * solver.boundary_flux(BoundaryId::well);
  const double exact =
      analytic::radial_darcy_rate(m.permeability, kH, m.viscosity, kRi, kRo, kPw, kPo);
  const double inflow = -4.0 * kH * solver.boundary_flux(BoundaryId::outer);
  std::printf(
      "radial Darcy: max |p - p_exact| = %.3e Pa; rate %.6e m^3/s (Eq. 3.26: %.6e), "
      "outer inflow %.6e\n",
      max_err, rate, exact, inflow);
  EXPECT_LT(max_err, 1e-3 * kPo);
  EXPECT_NEAR(rate / exact, 1.0, 5e-3);
  EXPECT_NEAR(inflow / exact, 1.0, 5e-3);
}

TEST(FemFlow, RisnesElasticZoneWithRadialFlow) {
  // Total radial and hoop stress against Eq. 3.27-3.28 (R_c = R_i, sigma_rc = P_i, beta = 1),
  // tolerance 1 % of the far-field stress.
  BiotSolver<2> solver(radial_flow_problem(2));
  solver.solve_steady();
  const double nu = solver.parameters().material.poisson_ratio;
  double max_err = 0.0;
  for (const double r : {0.0082, 0.01, 0.015, 0.025, 0.05, 0.079}) {
    const double th = 0.5;
    const auto s = solver.evaluate({{r * std::cos(th), r * std::sin(th), 0.0}});
    double rr, tt, rt;
    to_polar(s[0].total_stress, th, rr, tt, rt);
    const auto ex = analytic::risnes_elastic_stress(r, kRi, kRo, kPw, kSigma, kPw, kPo, nu, 1.0);
    std::printf("r = %.4f m: sigma_r %.4e (Risnes %.4e), sigma_theta %.4e (Risnes %.4e)\n", r, rr,
                ex.rr, tt, ex.tt);
    max_err = std::max({max_err, std::abs(rr - ex.rr), std::abs(tt - ex.tt)});
  }
  EXPECT_LT(max_err, 0.01 * kSigma);
}

}  // namespace
}  // namespace sandbridge::fem

namespace sandbridge::fem {
namespace {

TEST(FemSolvers, IterativeAgreesWithDirectAndIterationsStayFlat) {
  // FGMRES + block-triangular AMG preconditioner against the direct solver on the radial-flow
  // annulus: fields within 1e-6 relative on four refinement levels. Then the Krylov count must
  // stay flat under refinement: from level 2 on (below, the whole block fits ML's coarse direct
  // solve, 4-5 iterations) the finest count is at most 1.5 times the one at level 2.
  std::vector<unsigned int> iterations;
  for (unsigned int level = 0; level < 5; ++level) {
    auto p = radial_flow_problem(level);
    p.solver.linear_solver = LinearSolver::iterative;
    BiotSolver<2> iterative(p);
    iterative.solve_steady();
    iterations.push_back(iterative.last_statistics().linear_iterations);
    std::printf("level %u: %zu dofs, %u FGMRES iterations\n", level, iterative.n_dofs(),
                iterations.back());
    if (level == 4) {
      break;  // the direct comparison on 75,000 dofs would add seconds and no new information
    }
    p.solver.linear_solver = LinearSolver::direct;
    BiotSolver<2> direct(p);
    direct.solve_steady();
    const std::vector<std::array<double, 3>> pts = {
        {0.009 * std::cos(0.3), 0.009 * std::sin(0.3), 0}, {0.03, 0.02, 0.0}};
    const auto a = direct.evaluate(pts), b = iterative.evaluate(pts);
    for (std::size_t k = 0; k < pts.size(); ++k) {
      EXPECT_NEAR(b[k].pressure / kPo, a[k].pressure / kPo, 1e-6);
      EXPECT_NEAR(b[k].displacement[0] / a[k].displacement[0], 1.0, 1e-6);
      EXPECT_NEAR(b[k].total_stress[1] / a[k].total_stress[1], 1.0, 1e-6);
    }
  }
  EXPECT_LE(iterations.back(), 1.5 * iterations[2]);
  EXPECT_LE(iterations.back(), 40u);

  auto p = radial_flow_problem(1);
  p.material.biot_modulus = 1e12;
  BiotSolver<2> direct(p);
  p.solver.linear_solver = LinearSolver::iterative;
  BiotSolver<2> iterative(p);
  for (auto* s : {&direct, &iterative}) {
    s->solve_undrained();
    s->advance(1e-4);
  }
  const auto a = direct.evaluate({{0.012, 0.01, 0.0}}),
             b = iterative.evaluate({{0.012, 0.01, 0.0}});
  std::printf("transient step: %u FGMRES iterations\n",
              iterative.last_statistics().linear_iterations);
  EXPECT_NEAR(b[0].pressure / kPo, a[0].pressure / kPo, 1e-6);
  EXPECT_NEAR(b[0].displacement[0] / a[0].displacement[0], 1.0, 1e-5);
}

}  // namespace
}  // namespace sandbridge::fem
