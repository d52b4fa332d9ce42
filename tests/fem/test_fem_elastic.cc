// Lame thick-walled cylinder, Kirsch hole under anisotropic stress, and the convergence order of
// the displacement under uniform refinement.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fem/analytic/closed_forms.h"
#include "fem/biot_solver.h"
#include "tests/fem/fem_test_util.h"

namespace sandbridge::fem {
namespace {

using namespace testing;

constexpr double kRi = 0.1, kRo = 1.0, kPi = 5.0e6, kPo = 20.0e6;

BiotParameters lame_problem(unsigned int refinements, Element element) {
  auto p = quarter_annulus(kRi, kRo, 4, 2, refinements, element);
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, kPi),
                           mech(BoundaryId::outer, MechanicalType::normal_stress, kPo),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0),
                          hyd(BoundaryId::outer, HydraulicType::pressure, 0.0)};
  return p;
}

ExactSolution lame_exact(const MaterialParameters& m) {
  ExactSolution e;
  e.displacement = [g = m.shear_modulus(), nu = m.poisson_ratio](const std::array<double, 3>& x) {
    const double r = std::hypot(x[0], x[1]);
    const double ur = analytic::lame_radial_displacement(r, kRi, kRo, kPi, kPo, g, nu);
    return std::array<double, 3>{{ur * x[0] / r, ur * x[1] / r, 0.0}};
  };
  e.pressure = [](const std::array<double, 3>&) { return 0.0; };
  return e;
}

TEST(FemElastic, LameThickWalledCylinder) {
  // Tolerance: 0.5 % of the largest stress and of the wall displacement on a 32x16 Q2 mesh.
  BiotSolver<2> solver(lame_problem(3, Element::taylor_hood));
  solver.solve_steady();
  const auto& m = solver.parameters().material;
  std::vector<std::array<double, 3>> pts;
  for (const double r : {0.1001, 0.15, 0.3, 0.6, 0.999}) {
    for (const double th : {0.1, 0.7, 1.4}) {
      pts.push_back({r * std::cos(th), r * std::sin(th), 0.0});
    }
  }
  const auto s = solver.evaluate(pts);
  double max_stress_err = 0.0, max_u_err = 0.0;
  const double u_wall = std::abs(analytic::lame_radial_displacement(
      kRi, kRi, kRo, kPi, kPo, m.shear_modulus(), m.poisson_ratio));
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const double r = std::hypot(pts[k][0], pts[k][1]), th = std::atan2(pts[k][1], pts[k][0]);
    const auto exact = analytic::lame_stress(r, kRi, kRo, kPi, kPo);
    double rr, tt, rt;
    to_polar(s[k].total_stress, th, rr, tt, rt);
    max_stress_err =
        std::max({max_stress_err, std::abs(rr - exact.rr), std::abs(tt - exact.tt), std::abs(rt)});
    const double ur = s[k].displacement[0] * std::cos(th) + s[k].displacement[1] * std::sin(th);
    const double ur_exact = analytic::lame_radial_displacement(r, kRi, kRo, kPi, kPo,
                                                               m.shear_modulus(), m.poisson_ratio);
    max_u_err = std::max(max_u_err, std::abs(ur - ur_exact));
  }
  const double stress_scale = analytic::lame_stress(kRi, kRi, kRo, kPi, kPo).tt;
  std::printf("Lame: max stress error %.3e of %.3e, max u_r error %.3e of %.3e\n", max_stress_err,
              stress_scale, max_u_err, u_wall);
  EXPECT_LT(max_stress_err / std::abs(stress_scale), 5e-3);
  EXPECT_LT(max_u_err / u_wall, 5e-3);
}

class FemConvergence : public ::testing::TestWithParam<Element> {};

TEST_P(FemConvergence, DisplacementOrder) {
  // Expected L2 order: 3 for Q2 displacement, 2 for Q1; asserted >= expected - 0.3.
  const Element element = GetParam();
  const double expected = element == Element::taylor_hood ? 3.0 : 2.0;
  std::vector<double> errors;
  for (unsigned int level = 0; level < 4; ++level) {
    BiotSolver<2> solver(lame_problem(level, element));
    solver.solve_steady();
    const auto e = solver.errors(lame_exact(solver.parameters().material));
    errors.push_back(e.displacement_l2 / e.displacement_l2_exact);
  }
  for (std::size_t l = 1; l < errors.size(); ++l) {
    const double order = std::log2(errors[l - 1] / errors[l]);
    std::printf("%s level %zu: relative L2 error %.3e, observed order %.2f\n",
                element == Element::taylor_hood ? "Q2/Q1" : "Q1/Q1", l, errors[l], order);
    EXPECT_GT(order, expected - 0.3);
  }
}

INSTANTIATE_TEST_SUITE_P(Elements, FemConvergence,
                         ::testing::Values(Element::taylor_hood, Element::equal_order));

TEST(FemElastic, KirschAnisotropicWithWellPressure) {
  // sigma_H = 30 MPa, sigma_h = 20 MPa, p_w = 5 MPa. The outer boundary carries the exact Kirsch
  // traction, so the finite annulus reproduces the infinite-plate field. Tolerance: 1 % of
  // sigma_H on stresses, 1 % of the wall displacement.
  const double sH = 30e6, sh = 20e6, pw = 5e6, a = 0.1;
  auto p = quarter_annulus(a, 1.0, 6, 4, 3, Element::taylor_hood);
  p.initial.sigma_H = sH;
  p.initial.sigma_h = sh;
  MechanicalCondition outer = mech(BoundaryId::outer, MechanicalType::traction);
  outer.traction_function = [=](const std::array<double, 3>& x) {
    const double r = std::hypot(x[0], x[1]), th = std::atan2(x[1], x[0]);
    const auto s = analytic::kirsch_stress(r, th, a, sH, sh, pw);
    const double c = std::cos(th), n = std::sin(th);
    // Traction on the outward normal e_r, tension positive: -(s_rr e_r + s_rt e_t).
    return std::array<double, 3>{{-(s.rr * c - s.rt * n), -(s.rr * n + s.rt * c), 0.0}};
  };
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, pw), outer,
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0)};
  BiotSolver<2> solver(p);
  solver.solve_steady();
  const auto& m = solver.parameters().material;
  std::vector<std::array<double, 3>> pts;
  for (const double r : {0.1001, 0.12, 0.2, 0.5}) {
    for (const double th : {0.0005, 0.4, 0.8, 1.2, 1.5703}) {
      pts.push_back({r * std::cos(th), r * std::sin(th), 0.0});
    }
  }
  const auto s = solver.evaluate(pts);
  double max_stress_err = 0.0, max_u_err = 0.0, u_scale = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const double r = std::hypot(pts[k][0], pts[k][1]), th = std::atan2(pts[k][1], pts[k][0]);
    const auto ex = analytic::kirsch_stress(r, th, a, sH, sh, pw);
    double rr, tt, rt;
    to_polar(s[k].total_stress, th, rr, tt, rt);
    max_stress_err = std::max(
        {max_stress_err, std::abs(rr - ex.rr), std::abs(tt - ex.tt), std::abs(rt - ex.rt)});
    double ur, ut;
    analytic::kirsch_displacement(r, th, a, sH, sh, pw, m.shear_modulus(), m.poisson_ratio, ur, ut);
    const double c = std::cos(th), n = std::sin(th);
    const double fr = s[k].displacement[0] * c + s[k].displacement[1] * n;
    const double ft = -s[k].displacement[0] * n + s[k].displacement[1] * c;
    max_u_err = std::max({max_u_err, std::abs(fr - ur), std::abs(ft - ut)});
    u_scale = std::max(u_scale, std::abs(ur));
  }
  std::printf("Kirsch: max stress error %.3e Pa, max displacement error %.3e of %.3e m\n",
              max_stress_err, max_u_err, u_scale);
  EXPECT_LT(max_stress_err, 0.01 * sH);
  EXPECT_LT(max_u_err, 0.01 * u_scale);
  // Hoop stress at the wall in the sigma_H direction: 3 sigma_h - sigma_H - p_w.
  double rr, tt, rt;
  to_polar(s[0].total_stress, 0.0005, rr, tt, rt);
  EXPECT_NEAR(tt, 3 * sh - sH - pw, 0.01 * sH);
}

}  // namespace
}  // namespace sandbridge::fem

namespace sandbridge::fem {
namespace {

TEST(FemElastic3D, LameQuarterCylinderPlaneStrain) {
  // 3D quarter annulus with rollers on bottom and top (plane strain): wall displacement and hoop
  // stress against Lame within 1 %.
  auto p = testing::quarter_annulus(kRi, kRo, 4, 2, 1, Element::taylor_hood);
  p.mesh.height = 0.1;
  p.mesh.n_height_cells = 1;
  p.boundary.mechanical = {testing::mech(BoundaryId::well, MechanicalType::normal_stress, kPi),
                           testing::mech(BoundaryId::outer, MechanicalType::normal_stress, kPo),
                           testing::mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           testing::mech(BoundaryId::symmetry_y, MechanicalType::roller),
                           testing::mech(BoundaryId::bottom, MechanicalType::roller),
                           testing::mech(BoundaryId::top, MechanicalType::roller)};
  p.boundary.hydraulic = {testing::hyd(BoundaryId::well, HydraulicType::pressure, 0.0)};
  BiotSolver<3> solver(p);
  solver.solve_steady();
  const auto& m = solver.parameters().material;
  const double th = 0.6, r = 0.15;
  const auto s = solver.evaluate({{r * std::cos(th), r * std::sin(th), 0.05}});
  const double ur = s[0].displacement[0] * std::cos(th) + s[0].displacement[1] * std::sin(th);
  const double ur_exact =
      analytic::lame_radial_displacement(r, kRi, kRo, kPi, kPo, m.shear_modulus(), m.poisson_ratio);
  double rr, tt, rt;
  testing::to_polar(s[0].total_stress, th, rr, tt, rt);
  const auto ex = analytic::lame_stress(r, kRi, kRo, kPi, kPo);
  std::printf("3D Lame: u_r %.5e (exact %.5e), sigma_theta %.5e (exact %.5e), %zu dofs\n", ur,
              ur_exact, tt, ex.tt, solver.n_dofs());
  EXPECT_NEAR(ur / ur_exact, 1.0, 1e-2);
  EXPECT_NEAR(tt / ex.tt, 1.0, 1e-2);
  EXPECT_NEAR(s[0].total_stress[2], m.poisson_ratio * (ex.rr + ex.tt), 0.01 * ex.tt);
}

}  // namespace
}  // namespace sandbridge::fem

namespace sandbridge::fem {
namespace {

TEST(FemInterface, PointForcesAreCarriedToTheSupport) {
  // A block on a fixed base with two point forces on its top (the way a hybrid run hands band
  // reaction forces to the FEM): the reaction on the base, integrated from the stress of the
  // solution on the base (first order at the clamped corners), balances them within 3 %, and
  // save/restore returns the same state.
  BiotParameters p;
  p.mesh.geometry = Geometry::column;
  p.mesh.width = 1.0;
  p.mesh.height = 1.0;
  p.mesh.n_width_cells = 8;
  p.mesh.n_height_cells = 8;
  p.boundary.mechanical = {testing::mech(BoundaryId::bottom, MechanicalType::fixed)};
  p.boundary.hydraulic = {testing::hyd(BoundaryId::top, HydraulicType::pressure, 0.0)};
  BiotSolver<2> solver(p);
  solver.set_point_forces({{0.3, 0.9, 0.0}, {0.6, 0.8, 0.0}}, {{2e5, -1e6, 0.0}, {0.0, -5e5, 0.0}});
  solver.solve_steady();
  const auto reaction = solver.boundary_force(BoundaryId::bottom);
  std::printf("point forces: base reaction (%.4e, %.4e) N/m for applied (2e5, -1.5e6)\n",
              reaction[0], reaction[1]);
  EXPECT_NEAR(reaction[0] / -2e5, 1.0, 0.03);
  EXPECT_NEAR(reaction[1] / 1.5e6, 1.0, 0.03);
  const auto state = solver.save_state();
  const auto before = solver.evaluate({{0.5, 0.5, 0.0}})[0].displacement;
  solver.set_point_forces({}, {});
  solver.solve_steady();
  EXPECT_NEAR(solver.evaluate({{0.5, 0.5, 0.0}})[0].displacement[1], 0.0, 1e-15);
  solver.restore_state(state);
  EXPECT_DOUBLE_EQ(solver.evaluate({{0.5, 0.5, 0.0}})[0].displacement[1], before[1]);
}

}  // namespace
}  // namespace sandbridge::fem
