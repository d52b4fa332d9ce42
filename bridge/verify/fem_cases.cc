// Verification cases of the FEM far field: the Biot solver against closed forms. Each case runs
// a small mesh in well under a few seconds; the same problems, with more checks, are in
// tests/fem/.

#include <algorithm>
#include <cmath>
#include <memory>

#include "bridge/verify/verification.h"
#include "fem/analytic/closed_forms.h"
#include "fem/biot_solver.h"

namespace sandbridge::bridge {

namespace {

namespace an = fem::analytic;
using fem::BiotParameters;
using fem::BiotSolver;
using fem::BoundaryId;
using fem::Element;
using fem::HydraulicType;
using fem::MechanicalType;

fem::MechanicalCondition mech(BoundaryId b, MechanicalType t, double value = 0.0) {
  fem::MechanicalCondition c;
  c.boundary = b;
  c.type = t;
  c.value = value;
  return c;
}

fem::HydraulicCondition hyd(BoundaryId b, HydraulicType t, double value = 0.0) {
  fem::HydraulicCondition c;
  c.boundary = b;
  c.type = t;
  c.value = value;
  return c;
}

void to_polar(const std::array<double, 6>& s, double theta, double& rr, double& tt) {
  const double c = std::cos(theta), n = std::sin(theta);
  rr = s[0] * c * c + s[1] * n * n + 2.0 * s[3] * c * n;
  tt = s[0] * n * n + s[1] * c * c - 2.0 * s[3] * c * n;
}

std::array<double, 3> polar_point(double r, double theta) {
  return {{r * std::cos(theta), r * std::sin(theta), 0.0}};
}

/// Quarter annulus with rollers on the symmetry planes; Castlegate elastic constants.
BiotParameters quarter_annulus(double r_i, double r_o, unsigned int refinements,
                               Element element = Element::taylor_hood) {
  BiotParameters p;
  p.mesh.geometry = fem::Geometry::quarter_annulus;
  p.mesh.inner_radius = r_i;
  p.mesh.outer_radius = r_o;
  p.mesh.n_radial_cells = 4;
  p.mesh.n_circumferential_cells = 2;
  p.mesh.global_refinements = refinements;
  p.material.youngs_modulus = 6.0e9;
  p.material.poisson_ratio = 0.2;
  p.material.biot_modulus = 1.0e10;
  p.solver.element = element;
  return p;
}

constexpr double kLameRi = 0.1, kLameRo = 1.0, kLamePi = 5e6, kLamePo = 20e6;

BiotParameters lame_problem(unsigned int refinements, Element element) {
  auto p = quarter_annulus(kLameRi, kLameRo, refinements, element);
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, kLamePi),
                           mech(BoundaryId::outer, MechanicalType::normal_stress, kLamePo),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0)};
  return p;
}

std::vector<VerificationRow> lame_case() {
  BiotSolver<2> solver(lame_problem(3, Element::taylor_hood));
  solver.solve_steady();
  const auto& m = solver.parameters().material;
  const double th = 0.7;
  const auto s = solver.evaluate({polar_point(kLameRi, th), polar_point(3 * kLameRi, th)});
  std::vector<VerificationRow> rows;
  const double ur = s[0].displacement[0] * std::cos(th) + s[0].displacement[1] * std::sin(th);
  rows.push_back(
      relative_row("u_r at the wall [m]", ur,
                   an::lame_radial_displacement(kLameRi, kLameRi, kLameRo, kLamePi, kLamePo,
                                                m.shear_modulus(), m.poisson_ratio),
                   5e-3, "Lame cylinder, plane strain"));
  for (int k = 0; k < 2; ++k) {
    const double r = k == 0 ? kLameRi : 3 * kLameRi;
    double rr, tt;
    to_polar(s[k].total_stress, th, rr, tt);
    rows.push_back(relative_row("sigma_theta at r = " + std::to_string(r) + " m [Pa]", tt,
                                an::lame_stress(r, kLameRi, kLameRo, kLamePi, kLamePo).tt, 5e-3,
                                "Lame cylinder"));
  }
  return rows;
}

std::vector<VerificationRow> kirsch_case() {
  const double sH = 30e6, sh = 20e6, pw = 5e6, a = 0.1;
  auto p = quarter_annulus(a, 1.0, 3);
  p.mesh.n_radial_cells = 6;
  p.mesh.n_circumferential_cells = 4;
  p.initial.sigma_H = sH;
  p.initial.sigma_h = sh;
  auto outer = mech(BoundaryId::outer, MechanicalType::traction);
  outer.traction_function = [=](const std::array<double, 3>& x) {
    const double r = std::hypot(x[0], x[1]), th = std::atan2(x[1], x[0]);
    const auto s = an::kirsch_stress(r, th, a, sH, sh, pw);
    const double c = std::cos(th), n = std::sin(th);
    return std::array<double, 3>{{-(s.rr * c - s.rt * n), -(s.rr * n + s.rt * c), 0.0}};
  };
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, pw), outer,
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0)};
  BiotSolver<2> solver(p);
  solver.solve_steady();
  const auto& m = solver.parameters().material;
  const double th0 = 0.0005, th1 = 1.5703;
  const auto s = solver.evaluate({polar_point(a, th0), polar_point(a, th1)});
  double rr, tt0, tt1;
  to_polar(s[0].total_stress, th0, rr, tt0);
  to_polar(s[1].total_stress, th1, rr, tt1);
  double ur, ut;
  an::kirsch_displacement(a, th0, a, sH, sh, pw, m.shear_modulus(), m.poisson_ratio, ur, ut);
  const double ur_h = s[0].displacement[0] * std::cos(th0) + s[0].displacement[1] * std::sin(th0);
  return {relative_row("sigma_theta at the wall along sigma_H [Pa]", tt0,
                       an::kirsch_stress(a, th0, a, sH, sh, pw).tt, 1e-2, "Kirsch (1898)"),
          relative_row("sigma_theta at the wall along sigma_h [Pa]", tt1,
                       an::kirsch_stress(a, th1, a, sH, sh, pw).tt, 1e-2, "Kirsch (1898)"),
          relative_row("u_r at the wall along sigma_H [m]", ur_h, ur, 1e-2,
                       "Kirsch, drilling-induced displacement")};
}

constexpr double kRi = 0.008, kRo = 0.08, kH = 0.015, kPo = 10e6, kSigma = 70e6;

BiotSolver<2> radial_flow_solver() {
  auto p = quarter_annulus(kRi, kRo, 2);
  p.mesh.n_radial_cells = 8;
  p.mesh.n_circumferential_cells = 4;
  p.initial.sigma_H = p.initial.sigma_h = p.initial.sigma_v = kSigma;
  p.initial.pore_pressure = kPo;
  p.boundary.mechanical = {mech(BoundaryId::well, MechanicalType::normal_stress, 0.0),
                           mech(BoundaryId::outer, MechanicalType::in_situ),
                           mech(BoundaryId::symmetry_x, MechanicalType::roller),
                           mech(BoundaryId::symmetry_y, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0),
                          hyd(BoundaryId::outer, HydraulicType::pressure, kPo)};
  return BiotSolver<2>(p);
}

std::vector<VerificationRow> radial_darcy_case() {
  auto solver = radial_flow_solver();
  solver.solve_steady();
  const auto& m = solver.parameters().material;
  const double r = 0.02;
  const double p = solver.evaluate({polar_point(r, 0.5)})[0].pressure;
  return {
      relative_row("pressure at r = 20 mm [Pa]", p, an::radial_darcy_pressure(r, kRi, kRo, 0, kPo),
                   2e-3, "steady radial Darcy, log profile"),
      relative_row("flow rate into the well [m^3/s]",
                   4.0 * kH * solver.boundary_flux(BoundaryId::well),
                   an::radial_darcy_rate(m.permeability, kH, m.viscosity, kRi, kRo, 0, kPo), 5e-3,
                   "thesis Eq. 3.26")};
}

std::vector<VerificationRow> risnes_elastic_case() {
  auto solver = radial_flow_solver();
  solver.solve_steady();
  const double nu = solver.parameters().material.poisson_ratio;
  std::vector<VerificationRow> rows;
  for (const double r : {kRi, 2 * kRi, 5 * kRi}) {
    const auto s = solver.evaluate({polar_point(r, 0.5)});
    double rr, tt;
    to_polar(s[0].total_stress, 0.5, rr, tt);
    const auto ex = an::risnes_elastic_stress(r, kRi, kRo, 0.0, kSigma, 0.0, kPo, nu, 1.0);
    rows.push_back(relative_row("sigma_theta at r = " + std::to_string(r * 1e3) + " mm [Pa]", tt,
                                ex.tt, 1e-2, "Risnes (1982) elastic zone, thesis Eq. 3.28"));
  }
  const auto s = solver.evaluate({polar_point(2 * kRi, 0.5)});
  double rr, tt;
  to_polar(s[0].total_stress, 0.5, rr, tt);
  rows.push_back(
      relative_row("sigma_r at r = 16 mm [Pa]", rr,
                   an::risnes_elastic_stress(2 * kRi, kRi, kRo, 0, kSigma, 0, kPo, nu, 1).rr, 1e-2,
                   "Risnes (1982) elastic zone, thesis Eq. 3.27"));
  return rows;
}

BiotParameters terzaghi_problem(Element element, unsigned int n_cells, double biot_modulus) {
  BiotParameters p;
  p.mesh.geometry = fem::Geometry::column;
  p.mesh.width = 0.1;
  p.mesh.height = 1.0;
  p.mesh.n_width_cells = 1;
  p.mesh.n_height_cells = n_cells;
  p.material.youngs_modulus = 1.0e9;
  p.material.poisson_ratio = 0.25;
  p.material.biot_modulus = biot_modulus;
  p.material.permeability = 1.0e-13;
  p.solver.element = element;
  p.solver.mode = fem::Mode::transient;
  p.boundary.mechanical = {mech(BoundaryId::top, MechanicalType::normal_stress, 1e6),
                           mech(BoundaryId::bottom, MechanicalType::roller),
                           mech(BoundaryId::left, MechanicalType::roller),
                           mech(BoundaryId::right, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::top, HydraulicType::pressure, 0.0)};
  return p;
}

std::vector<VerificationRow> terzaghi_case() {
  BiotSolver<2> solver(terzaghi_problem(Element::taylor_hood, 32, 1e10));
  const auto& m = solver.parameters().material;
  const double l = m.bulk_modulus() + 4.0 / 3.0 * m.shear_modulus();
  const double c = m.consolidation_coefficient();
  const double p0 = an::terzaghi_initial_pressure(1e6, 1.0, m.inverse_biot_modulus(), l);
  solver.solve_undrained();
  const std::array<double, 3> top{{0.05, 1.0, 0.0}};
  const double s0 = -solver.evaluate({top})[0].displacement[1];
  const double s_inf = 1e6 / l;
  const double dt = 0.0025 / c;
  for (int n = 0; n < 80; ++n) {
    solver.advance(dt);
  }
  const double t = solver.time();
  std::vector<VerificationRow> rows;
  for (const double z : {0.0, 0.5}) {
    rows.push_back(absolute_row("p/p0 at z/H = " + std::to_string(z) + ", T = 0.2",
                                solver.evaluate({{0.05, z, 0.0}})[0].pressure / p0,
                                an::terzaghi_pressure(z, t, 1.0, p0, c) / p0, 0.015,
                                "Terzaghi, thesis Eq. 4.63-4.67"));
  }
  const double s = -solver.evaluate({top})[0].displacement[1];
  rows.push_back(absolute_row("degree of consolidation at T = 0.2", (s - s0) / (s_inf - s0),
                              an::terzaghi_degree_of_consolidation(t, 1.0, c), 0.015,
                              "Terzaghi, thesis Eq. 4.67"));
  return rows;
}

std::vector<VerificationRow> mandel_case() {
  const double a = 1.0, force = 1e6;
  BiotParameters p;
  p.mesh.geometry = fem::Geometry::column;
  p.mesh.width = a;
  p.mesh.height = a;
  p.mesh.n_width_cells = 12;
  p.mesh.n_height_cells = 6;
  p.material.youngs_modulus = 1e9;
  p.material.poisson_ratio = 0.1;
  p.material.biot_modulus = 1.7e9;
  p.material.permeability = 1e-13;
  p.solver.mode = fem::Mode::transient;
  p.boundary.mechanical = {mech(BoundaryId::top, MechanicalType::rigid_platen, force),
                           mech(BoundaryId::bottom, MechanicalType::roller),
                           mech(BoundaryId::left, MechanicalType::roller)};
  p.boundary.hydraulic = {hyd(BoundaryId::right, HydraulicType::pressure, 0.0)};
  BiotSolver<2> solver(p);
  const auto& m = solver.parameters().material;
  const double nu = m.poisson_ratio, nu_u = m.undrained_poisson_ratio(), b = m.skempton_b();
  const double c = m.consolidation_coefficient();
  const double p0 = an::mandel_initial_pressure(a, force, b, nu_u);
  solver.solve_undrained();
  const std::array<double, 3> centre{{0.0, 0.5, 0.0}};
  const double p_start = solver.evaluate({centre})[0].pressure;
  double peak = p_start;
  const double dt = 0.002 / c;
  for (int n = 0; n < 25; ++n) {
    solver.advance(dt);
    peak = std::max(peak, solver.evaluate({centre})[0].pressure);
  }
  double exact_peak = p0;
  for (double tt = 0.001; tt < 0.3; tt += 0.001) {
    exact_peak = std::max(exact_peak, an::mandel_pressure(0.0, tt / c, a, force, b, nu, nu_u, c));
  }
  // Undrained: uniform p0 in theory; the drained edge x = a pulls the discrete value down a little.
  return {relative_row("undrained centre pressure [Pa]", p_start, p0, 2e-2,
                       "Mandel (Cheng & Detournay 1988)"),
          relative_row("centre pressure at T = 0.05 [Pa]", solver.evaluate({centre})[0].pressure,
                       an::mandel_pressure(0.0, solver.time(), a, force, b, nu, nu_u, c), 3e-2,
                       "Mandel (Cheng & Detournay 1988)"),
          absolute_row("Mandel-Cryer peak / p0", peak / p0, exact_peak / p0, 0.02,
                       "Mandel series, peak over T < 0.3")};
}

std::vector<VerificationRow> convergence_case() {
  std::vector<VerificationRow> rows;
  for (const Element element : {Element::taylor_hood, Element::equal_order}) {
    double previous = 0.0, order = 0.0;
    for (unsigned int level = 1; level < 4; ++level) {
      BiotSolver<2> solver(lame_problem(level, element));
      solver.solve_steady();
      fem::ExactSolution exact;
      const double g = solver.parameters().material.shear_modulus();
      const double nu = solver.parameters().material.poisson_ratio;
      exact.displacement = [=](const std::array<double, 3>& x) {
        const double r = std::hypot(x[0], x[1]);
        const double ur =
            an::lame_radial_displacement(r, kLameRi, kLameRo, kLamePi, kLamePo, g, nu);
        return std::array<double, 3>{{ur * x[0] / r, ur * x[1] / r, 0.0}};
      };
      const double e = solver.errors(exact).displacement_l2;
      if (level > 1) {
        order = std::log2(previous / e);
      }
      previous = e;
    }
    const bool th = element == Element::taylor_hood;
    rows.push_back(absolute_row(std::string("observed L2 order of u, ") + (th ? "Q2" : "Q1"), order,
                                th ? 3.0 : 2.0, 0.3, "a priori estimate h^(k+1)"));
  }
  return rows;
}

std::vector<VerificationRow> oscillation_case() {
  double deviation[2];
  int k = 0;
  for (const Element element : {Element::taylor_hood, Element::equal_order}) {
    auto p = terzaghi_problem(element, 20, 1e14);
    p.solver.undrained_initial_step = false;
    BiotSolver<2> solver(p);
    const auto& m = solver.parameters().material;
    const double p0 = an::terzaghi_initial_pressure(
        1e6, 1.0, m.inverse_biot_modulus(), m.bulk_modulus() + 4.0 / 3.0 * m.shear_modulus());
    solver.advance(1e-6 / m.consolidation_coefficient());
    std::vector<std::array<double, 3>> pts;
    std::vector<double> ps;
    solver.pressure_nodes(pts, ps);
    deviation[k] = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (pts[i][1] < 0.6) {
        deviation[k] = std::max(deviation[k], std::abs(ps[i] - p0) / p0);
      }
    }
    ++k;
  }
  return {absolute_row("Taylor-Hood |p - p0|/p0, lower 60 % of column", deviation[0], 0.0, 0.01,
                       "undrained limit: p = p0"),
          absolute_row("Q1/Q1 checkerboard present (deviation > 0.3)", deviation[1] > 0.3 ? 1 : 0,
                       1.0, 0.0, "known inf-sup failure of equal order")};
}

std::vector<VerificationRow> duncan_fama_case() {
  // Table 3.1 rock at 60 MPa without flow, R_0 = 20 R_w, drilling in 6 load steps.
  const double rw = 0.008, sigma = 60e6, c = 4.3e6, phi = 46.5;
  auto p = quarter_annulus(rw, 20 * rw, 0);
  p.mesh.n_radial_cells = 48;
  p.mesh.n_circumferential_cells = 4;
  p.material.plasticity = true;
  p.material.cohesion = c;
  p.material.friction_angle = phi;
  p.initial.sigma_H = p.initial.sigma_h = p.initial.sigma_v = sigma;
  p.boundary.hydraulic = {hyd(BoundaryId::well, HydraulicType::pressure, 0.0)};
  std::unique_ptr<BiotSolver<2>> solver;
  for (int step = 1; step <= 6; ++step) {
    p.boundary.mechanical = {
        mech(BoundaryId::well, MechanicalType::normal_stress, sigma * (1.0 - step / 6.0)),
        mech(BoundaryId::outer, MechanicalType::in_situ),
        mech(BoundaryId::symmetry_x, MechanicalType::roller),
        mech(BoundaryId::symmetry_y, MechanicalType::roller)};
    if (!solver) {
      solver = std::make_unique<BiotSolver<2>>(p);
    } else {
      solver->set_boundary_conditions(p.boundary);
    }
    solver->solve_steady();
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
  return {relative_row("plastic radius, 60 MPa, no flow [m]", rc,
                       an::duncan_fama_plastic_radius(rw, sigma, 0.0, c, phi * M_PI / 180.0), 0.05,
                       "Duncan-Fama ground reaction")};
}

}  // namespace

std::vector<VerificationCase> fem_verification_cases() {
  return {
      {"fem-lame", "FEM thick-walled cylinder under inner and outer pressure", lame_case},
      {"fem-kirsch", "FEM hole under sigma_H != sigma_h with well pressure", kirsch_case},
      {"fem-radial-darcy", "FEM steady radial flow to the well", radial_darcy_case},
      {"fem-risnes-elastic", "FEM drained elastic annulus with radial flow", risnes_elastic_case},
      {"fem-terzaghi", "FEM 1D consolidation", terzaghi_case},
      {"fem-mandel", "FEM Mandel's problem with the Mandel-Cryer rise", mandel_case},
      {"fem-convergence", "FEM displacement error order under refinement", convergence_case},
      {"fem-duncan-fama", "FEM Mohr-Coulomb plastic radius around the well, no flow",
       duncan_fama_case},
      {"fem-q1q1-oscillation", "FEM pressure oscillation of Q1/Q1 at a small time step",
       oscillation_case},
  };
}

}  // namespace sandbridge::bridge
