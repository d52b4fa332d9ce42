// Transient Biot: Terzaghi consolidation (thesis Eq. 4.63-4.67), Mandel's problem with the
// Mandel-Cryer rise, and the spurious pressure oscillation of equal-order Q1/Q1 elements at a
// small time step, which Taylor-Hood does not show.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fem/analytic/closed_forms.h"
#include "fem/biot_solver.h"
#include "tests/fem/fem_test_util.h"

namespace sandbridge::fem {
namespace {

using namespace testing;

constexpr double kLoad = 1.0e6;  // Pa

BiotParameters terzaghi_problem(Element element, unsigned int n_cells, double biot_modulus) {
  BiotParameters p;
  p.mesh.geometry = Geometry::column;
  p.mesh.width = 0.1;
  p.mesh.height = 1.0;
  p.mesh.n_width_cells = 1;
  p.mesh.n_height_cells = n_cells;
  p.material.youngs_modulus = 1.0e9;
  p.material.poisson_ratio = 0.25;
  p.material.biot_coefficient = 1.0;
  p.material.biot_modulus = biot_modulus;
  p.material.permeability = 1.0e-13;
  p.material.viscosity = 1.0e-3;
  p.solver.element = element;
  p.solver.mode = Mode::transient;
  p.boundary.mechanical = {mech(BoundaryId::top, MechanicalType::normal_stress, kLoad),
                           mech(BoundaryId::bottom, MechanicalType::roller),
                           mech(BoundaryId::left, MechanicalType::roller),
                           mech(BoundaryId::right, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::top, HydraulicType::pressure, 0.0)};
  return p;
}

double oedometric_modulus(const MaterialParameters& m) {
  return m.bulk_modulus() + 4.0 / 3.0 * m.shear_modulus();
}

TEST(FemConsolidation, Terzaghi) {
  // Pressure at z/H = 0, 0.25, 0.5, 0.75 and times T = c t/H^2 = 0.05, 0.2, 0.5 within 1.5 % of
  // p0; degree of consolidation from the top settlement within 0.015 (absolute).
  BiotSolver<2> solver(terzaghi_problem(Element::taylor_hood, 32, 1.0e10));
  const auto& m = solver.parameters().material;
  const double c = m.consolidation_coefficient();
  const double l = oedometric_modulus(m);
  const double p0 = analytic::terzaghi_initial_pressure(kLoad, 1.0, m.inverse_biot_modulus(), l);
  const double h = 1.0;
  solver.solve_undrained();
  const auto top = std::array<double, 3>{{0.05, h, 0.0}};
  const double s0 = -solver.evaluate({top})[0].displacement[1];
  const double s_inf = kLoad * h / l;
  EXPECT_NEAR(solver.evaluate({{0.05, 0.3, 0.0}})[0].pressure / p0, 1.0, 1e-5);
  const double dt = 0.0025 * h * h / c;
  double t = 0.0;
  double max_p_err = 0.0, max_u_err = 0.0;
  for (const double target : {0.05, 0.2, 0.5}) {
    while (t < target * h * h / c - 1e-9 * dt) {
      solver.advance(dt);
      t += dt;
    }
    for (const double z : {0.0, 0.25, 0.5, 0.75}) {
      const double p = solver.evaluate({{0.05, z * h, 0.0}})[0].pressure;
      const double exact = analytic::terzaghi_pressure(z * h, t, h, p0, c);
      max_p_err = std::max(max_p_err, std::abs(p - exact) / p0);
    }
    const double s = -solver.evaluate({top})[0].displacement[1];
    const double u = (s - s0) / (s_inf - s0);
    const double u_exact = analytic::terzaghi_degree_of_consolidation(t, h, c);
    std::printf("Terzaghi T = %.2f: U = %.4f (exact %.4f)\n", target, u, u_exact);
    max_u_err = std::max(max_u_err, std::abs(u - u_exact));
  }
  std::printf("Terzaghi: max pressure error %.3e p0, max U error %.3e\n", max_p_err, max_u_err);
  EXPECT_LT(max_p_err, 0.015);
  EXPECT_LT(max_u_err, 0.015);
}

TEST(FemConsolidation, MandelWithCryerRise) {
  // Quarter of the slab, a = b = 1 m, rigid platen on top. Centre and mid-width pressure within
  // 3 % of p0 at T = c t/a^2 = 0.01, 0.05, 0.1, 0.3; the centre pressure must rise above its
  // undrained value (Mandel-Cryer effect) as the exact solution does.
  const double a = 1.0, force = 1.0e6;
  BiotParameters p;
  p.mesh.geometry = Geometry::column;
  p.mesh.width = a;
  p.mesh.height = a;
  p.mesh.n_width_cells = 12;
  p.mesh.n_height_cells = 6;
  p.material.youngs_modulus = 1.0e9;
  p.material.poisson_ratio = 0.1;
  p.material.biot_coefficient = 1.0;
  p.material.biot_modulus = 1.7e9;
  p.material.permeability = 1.0e-13;
  p.material.viscosity = 1.0e-3;
  p.solver.mode = Mode::transient;
  p.boundary.mechanical = {mech(BoundaryId::top, MechanicalType::rigid_platen, force),
                           mech(BoundaryId::bottom, MechanicalType::roller),
                           mech(BoundaryId::left, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::right, HydraulicType::pressure, 0.0)};
  BiotSolver<2> solver(p);
  const auto& m = solver.parameters().material;
  const double nu = m.poisson_ratio, nu_u = m.undrained_poisson_ratio(), b = m.skempton_b();
  const double c = m.consolidation_coefficient();
  const double p0 = analytic::mandel_initial_pressure(a, force, b, nu_u);
  solver.solve_undrained();
  const double p_centre_0 = solver.evaluate({{0.0, 0.5, 0.0}})[0].pressure;
  std::printf("Mandel: undrained centre pressure %.4e (exact %.4e), nu_u = %.3f, B = %.3f\n",
              p_centre_0, p0, nu_u, b);
  EXPECT_NEAR(p_centre_0 / p0, 1.0, 0.01);
  const double dt = 0.002 * a * a / c;
  double t = 0.0, max_err = 0.0, peak = p_centre_0;
  for (const double target : {0.01, 0.05, 0.1, 0.3}) {
    while (t < target * a * a / c - 1e-9 * dt) {
      solver.advance(dt);
      t += dt;
      peak = std::max(peak, solver.evaluate({{0.0, 0.5, 0.0}})[0].pressure);
    }
    for (const double x : {0.0, 0.5}) {
      const double ph = solver.evaluate({{x, 0.5, 0.0}})[0].pressure;
      const double exact = analytic::mandel_pressure(x, t, a, force, b, nu, nu_u, c);
      std::printf("Mandel T = %.2f x = %.1f: p = %.4e (exact %.4e)\n", target, x, ph, exact);
      max_err = std::max(max_err, std::abs(ph - exact) / p0);
    }
  }
  double exact_peak = p0;
  for (double tt = 0.001; tt < 0.3; tt += 0.001) {
    exact_peak = std::max(exact_peak,
                          analytic::mandel_pressure(0.0, tt * a * a / c, a, force, b, nu, nu_u, c));
  }
  std::printf("Mandel: max error %.3e p0; centre peak %.4f p0 (exact %.4f p0)\n", max_err,
              peak / p0, exact_peak / p0);
  EXPECT_LT(max_err, 0.03);
  EXPECT_GT(peak / p_centre_0, 1.02);
  EXPECT_NEAR(peak / p0, exact_peak / p0, 0.02);
}

/// Oscillation measures on the nodal pressures along the column axis: the largest overshoot above
/// the undrained p0 (relative), and the largest deviation from p0 in the lower 60 % of the
/// column, outside the drained boundary layer at the top.
void oscillation_measure(const BiotSolver<2>& solver, double p0, double height, double& overshoot,
                         double& interior_deviation) {
  std::vector<std::array<double, 3>> pts;
  std::vector<double> ps;
  solver.pressure_nodes(pts, ps);
  overshoot = 0.0;
  interior_deviation = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i][0] > 1e-12) {
      continue;
    }
    overshoot = std::max(overshoot, (ps[i] - p0) / p0);
    if (pts[i][1] < 0.6 * height) {
      interior_deviation = std::max(interior_deviation, std::abs(ps[i] - p0) / p0);
    }
  }
}

TEST(FemConsolidation, EqualOrderOscillatesTaylorHoodDoesNot) {
  // Nearly incompressible constituents (M = 1e14 Pa) and one tiny step (T = c dt/H^2 = 1e-6) after
  // a sudden load. Q1/Q1 gives a checkerboard pressure through the whole column; Taylor-Hood
  // only a decaying ripple next to the drained top. Both are measured; asserted: Taylor-Hood
  // within 1 % of p0 in the lower 60 % of the column, Q1/Q1 off by more than 30 % there, and the
  // Q1/Q1 overshoot at least twice the Taylor-Hood one.
  double overshoot[2], interior[2];
  int k = 0;
  const double height = 1.0;
  for (const Element element : {Element::taylor_hood, Element::equal_order}) {
    auto p = terzaghi_problem(element, 20, 1.0e14);
    p.solver.undrained_initial_step = false;
    BiotSolver<2> solver(p);
    const auto& m = solver.parameters().material;
    const double p0 = analytic::terzaghi_initial_pressure(kLoad, 1.0, m.inverse_biot_modulus(),
                                                          oedometric_modulus(m));
    solver.advance(1e-6 * height * height / m.consolidation_coefficient());
    oscillation_measure(solver, p0, height, overshoot[k], interior[k]);
    std::printf("%s: overshoot %.3e p0, interior deviation %.3e p0\n",
                element == Element::taylor_hood ? "Taylor-Hood" : "Q1/Q1", overshoot[k],
                interior[k]);
    ++k;
  }
  EXPECT_LT(interior[0], 0.01);
  EXPECT_GT(interior[1], 0.3);
  EXPECT_GT(overshoot[1], 2.0 * overshoot[0]);
}

}  // namespace
}  // namespace sandbridge::fem
