// Darcy flow on the cylindrical block grid (thesis Eq. 3.7-3.10, Appendix A):
// - steady radial flow between two pressures: nodal pressures against the logarithmic profile
//   within 1 % of P_0 - P_i and the well flow rate against Eq. 3.26 within 1 % (9 x 18 x 2);
// - second-order convergence of both under uniform radial refinement (observed order > 1.8);
// - on geometric spacing the logarithmic profile is reproduced at the nodes to round-off;
// - transient mass balance (storage change + boundary outflow + porosity source = 0) to
//   round-off, with heterogeneous permeability, porosity rates and a pressure schedule;
// - a uniform porosity source in steady state against its closed form, second order;
// - implicit Euler first order in time against a fine-step reference;
// - the factorisation is reused while permeability, porosity and dt stay the same;
// - radii closed and pressures on the platens: the linear vertical profile to round-off and the
//   flow through the column;
// - bad input is rejected with the parameter named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dem/spf/darcy_flow.h"

namespace sandbridge::spf {
namespace {

constexpr double kDarcy = 9.869233e-13;

struct RadialError {
  double pressure = 0.0;  // max |P - P_exact| / (P_0 - P_i)
  double rate = 0.0;      // |q - q_exact| / q_exact
};

RadialError steady_radial(int n_r, int n_theta, int n_z, RadialSpacing spacing) {
  GridParameters g;  // Table 3.1: R_i = 8 mm, R_0 = 80 mm, h = 15 mm
  g.n_r = n_r;
  g.n_theta = n_theta;
  g.n_z = n_z;
  g.spacing = spacing;
  FlowParameters f;
  f.permeability = 0.6 * kDarcy;
  f.viscosity = 1.0e-3;
  f.well_pressure = 0.0;
  f.outer_pressure = 1.0e6;
  DarcyFlow flow(g, f);
  flow.solve_steady();
  const CylindricalGrid& grid = flow.grid();
  const double pi = f.well_pressure, p0 = f.outer_pressure;
  const double lnr = std::log(g.outer_radius / g.inner_radius);
  RadialError e;
  for (std::size_t n = 0; n < grid.n_nodes(); ++n) {
    const double r = grid.r(grid.node_ijk(n)[0]);
    const double exact = pi + (p0 - pi) * std::log(r / g.inner_radius) / lnr;
    e.pressure = std::max(e.pressure, std::abs(flow.pressure()[n] - exact) / (p0 - pi));
  }
  // Eq. 3.26: q = 2 pi k h (P_0 - P_i) / (mu ln(R_0/R_i)), towards the well.
  const double q = 2.0 * M_PI * f.permeability * g.height * (p0 - pi) / (f.viscosity * lnr);
  e.rate = std::abs(flow.boundary_fluxes().well - q) / q;
  // Steady, no sources: what leaves through the well enters through the outer radius.
  EXPECT_NEAR(flow.boundary_fluxes().outer, -flow.boundary_fluxes().well, 1e-12 * q);
  return e;
}

TEST(DarcySteady, RadialFlowThesisGrid) {
  const RadialError e = steady_radial(9, 18, 2, RadialSpacing::geometric);
  EXPECT_LT(e.pressure, 0.01);
  EXPECT_LT(e.rate, 0.01);
  std::printf("9x18x2 geometric: pressure error %.3e, rate error %.3e\n", e.pressure, e.rate);
  const RadialError u = steady_radial(18, 18, 2, RadialSpacing::uniform);
  EXPECT_LT(u.pressure, 0.01);
  EXPECT_LT(u.rate, 0.01);
  std::printf("18x18x2 uniform: pressure error %.3e, rate error %.3e\n", u.pressure, u.rate);
}

TEST(DarcySteady, GeometricSpacingIsExactAtTheNodes) {
  const RadialError e = steady_radial(6, 12, 1, RadialSpacing::geometric);
  EXPECT_LT(e.pressure, 1e-12);
}

TEST(DarcySteady, SecondOrderUnderRefinement) {
  std::vector<RadialError> errors;
  for (int n : {4, 8, 16, 32, 64})
    errors.push_back(steady_radial(n, 8, 1, RadialSpacing::uniform));
  for (std::size_t m = 1; m < errors.size(); ++m) {
    const double order_p = std::log2(errors[m - 1].pressure / errors[m].pressure);
    const double order_q = std::log2(errors[m - 1].rate / errors[m].rate);
    std::printf("n_r %d: pressure error %.3e (order %.3f), rate error %.3e (order %.3f)\n", 4 << m,
                errors[m].pressure, order_p, errors[m].rate, order_q);
    if (m >= 3) {  // asymptotic range: n_r 16 -> 32 -> 64
      EXPECT_GT(order_p, 1.8);
      EXPECT_GT(order_q, 1.8);
    }
  }
}

TEST(DarcyTransient, MassBalanceToRoundOff) {
  GridParameters g;
  g.n_r = 7;
  g.n_theta = 10;
  g.n_z = 3;
  FlowParameters f;
  f.outer_pressure = 2.0e6;
  DarcyFlow flow(g, f);
  const std::size_t nb = flow.grid().n_blocks();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> k(nb), phi(nb), rate(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    k[b] = f.permeability * (0.2 + 5.0 * u(rng));
    phi[b] = 0.15 + 0.2 * u(rng);
    rate[b] = 1.0e-3 * (u(rng) - 0.5);
  }
  flow.set_permeability(k);
  flow.set_porosity(phi);
  flow.set_porosity_rate(rate);
  flow.set_uniform_pressure(2.0e6);
  flow.set_outer_pressure_schedule({{0.0, 2.0e6}, {0.5, 3.0e6}, {1.0, 2.5e6}});
  const double dt = 0.05;
  for (int step = 0; step < 30; ++step) {
    flow.advance(dt);
    const BoundaryFluxes& q = flow.boundary_fluxes();
    const double scale = std::abs(q.well) + std::abs(q.outer) + std::abs(flow.storage_rate()) +
                         std::abs(flow.porosity_source());
    const double residual = flow.storage_rate() + flow.porosity_source() + q.total();
    EXPECT_LT(std::abs(residual), 1e-12 * scale) << "step " << step;
    EXPECT_EQ(q.top, 0.0);
    EXPECT_EQ(q.bottom, 0.0);
  }
  EXPECT_EQ(flow.n_factorisations(), 1);
  // The schedule ends at 2.5 MPa.
  EXPECT_DOUBLE_EQ(flow.pressure()[flow.grid().node(g.n_r, 0, 0)], 2.5e6);
  // A new permeability field asks for a new factorisation; so does a new dt.
  flow.set_permeability(std::vector<double>(nb, f.permeability));
  flow.advance(dt);
  flow.advance(2 * dt);
  EXPECT_EQ(flow.n_factorisations(), 3);
}

TEST(DarcyTransient, ApproachesTheSteadyState) {
  GridParameters g;
  g.n_theta = 6;
  g.n_z = 1;
  g.spacing = RadialSpacing::geometric;
  FlowParameters f;
  DarcyFlow flow(g, f);
  flow.set_uniform_pressure(0.0);
  // Diffusivity k / (mu phi C_f) ~ 5e3 m^2/s: R_0^2 / D ~ 1e-6 s.
  for (int step = 0; step < 200; ++step)
    flow.advance(1.0e-5);
  DarcyFlow steady(g, f);
  steady.solve_steady();
  for (std::size_t n = 0; n < flow.grid().n_nodes(); ++n)
    EXPECT_NEAR(flow.pressure()[n], steady.pressure()[n], 1e-6 * f.outer_pressure);
}

TEST(DarcyTransient, FieldOnTheOuterBoundary) {
  GridParameters g;
  g.n_r = 4;
  g.n_theta = 8;
  g.n_z = 2;
  DarcyFlow flow(g, FlowParameters{});
  std::vector<double> field(8 * 3);
  for (std::size_t m = 0; m < field.size(); ++m)
    field[m] = 1.0e5 * static_cast<double>(m);
  flow.set_outer_pressure(field);
  flow.solve_steady();
  for (std::size_t k = 0; k <= 2; ++k)
    for (std::size_t j = 0; j < 8; ++j)
      EXPECT_EQ(flow.pressure()[flow.grid().node(4, j, k)], field[k * 8 + j]);
  const std::vector<double> out = flow.outer_node_outflow();
  double sum = 0.0;
  for (double q : out)
    sum += q;
  EXPECT_NEAR(sum, flow.boundary_fluxes().outer, 1e-12 * std::abs(sum));
  EXPECT_THROW(flow.set_outer_pressure(std::vector<double>(5, 0.0)), std::invalid_argument);
}

// Uniform d(phi)/dt = s in steady state: (k/mu)(1/r)(r P')' = s, so
// P = mu s r^2/(4k) + A ln r + B with P(R_i) = P_i, P(R_0) = P_0 (Eq. 3.10 without storage).
TEST(DarcySteady, UniformPorositySourceSecondOrder) {
  const double s = 2.0e-3;  // 1/s, dilating: draws fluid in from both boundaries
  std::vector<double> errors;
  for (int n : {16, 32, 64}) {
    GridParameters g;
    g.n_r = n;
    g.n_theta = 6;
    g.n_z = 1;
    g.spacing = RadialSpacing::uniform;
    FlowParameters f;
    f.well_pressure = 1.0e6;
    f.outer_pressure = 1.0e6;
    DarcyFlow flow(g, f);
    flow.set_porosity_rate(std::vector<double>(flow.grid().n_blocks(), s));
    flow.solve_steady();
    const double c = f.viscosity * s / (4.0 * f.permeability);
    const double ri = g.inner_radius, ro = g.outer_radius;
    // P = c r^2 + A ln(r/R_i) + B
    const double b = f.well_pressure - c * ri * ri;
    const double a = (f.outer_pressure - c * ro * ro - b) / std::log(ro / ri);
    double worst = 0.0, scale = 0.0;
    for (std::size_t m = 0; m < flow.grid().n_nodes(); ++m) {
      const double r = flow.grid().r(flow.grid().node_ijk(m)[0]);
      const double exact = c * r * r + a * std::log(r / ri) + b;
      worst = std::max(worst, std::abs(flow.pressure()[m] - exact));
      scale = std::max(scale, std::abs(exact - f.well_pressure));
    }
    errors.push_back(worst / scale);
    // Steady mass balance: what the dilation draws in enters through the two boundaries.
    const double volume = M_PI * (ro * ro - ri * ri) * g.height;
    EXPECT_NEAR(flow.boundary_fluxes().total(), -s * volume, 1e-10 * s * volume);
    EXPECT_LT(flow.boundary_fluxes().well, 0.0);
    EXPECT_LT(flow.boundary_fluxes().outer, 0.0);
  }
  for (std::size_t m = 1; m < errors.size(); ++m) {
    const double order = std::log2(errors[m - 1] / errors[m]);
    std::printf("uniform source, n_r %d: error %.3e, order %.3f\n", 16 << m, errors[m], order);
    EXPECT_GT(order, 1.8);
  }
  EXPECT_LT(errors.back(), 0.01);
}

// Implicit Euler is first order in time: errors against a fine-step reference on the same grid
// halve with dt.
TEST(DarcyTransient, FirstOrderInTime) {
  GridParameters g;
  g.n_r = 6;
  g.n_theta = 6;
  g.n_z = 1;
  FlowParameters f;
  const double t_end = 4.0e-7;  // comparable with the diffusion time of the cylinder
  auto run = [&](int n_steps) {
    DarcyFlow flow(g, f);
    flow.set_uniform_pressure(0.0);
    for (int s = 0; s < n_steps; ++s)
      flow.advance(t_end / n_steps);
    return flow.pressure();
  };
  const std::vector<double> reference = run(5120);
  std::vector<double> errors;
  for (int n : {10, 20, 40, 80}) {
    const std::vector<double> p = run(n);
    double worst = 0.0;
    for (std::size_t m = 0; m < p.size(); ++m)
      worst = std::max(worst, std::abs(p[m] - reference[m]) / f.outer_pressure);
    errors.push_back(worst);
  }
  for (std::size_t m = 1; m < errors.size(); ++m) {
    const double order = std::log2(errors[m - 1] / errors[m]);
    std::printf("dt = t/%d: error %.3e, order %.3f\n", 10 << m, errors[m], order);
    EXPECT_GT(order, 0.85);
    EXPECT_LT(order, 1.3);
  }
}

TEST(DarcySteady, VerticalFlowBetweenThePlatens) {
  // Radii closed, pressures on both platens: the profile is linear in z at every node and the
  // flow through the column is k A (P_bottom - P_top) / (mu h), out at the top, in at the base.
  GridParameters g;
  g.n_z = 6;
  FlowParameters f;
  f.boundaries.well = f.boundaries.outer = FlowBoundary::no_flow;
  f.boundaries.bottom = f.boundaries.top = FlowBoundary::given_pressure;
  f.bottom_pressure = 2.0e6;
  f.top_pressure = 5.0e5;
  DarcyFlow flow(g, f);
  flow.solve_steady();
  const CylindricalGrid& grid = flow.grid();
  for (std::size_t n = 0; n < grid.n_nodes(); ++n) {
    const double s = (grid.node_position(n).z - g.bottom) / g.height;
    EXPECT_NEAR(flow.pressure()[n], f.bottom_pressure + s * (f.top_pressure - f.bottom_pressure),
                1e-9 * f.bottom_pressure);
  }
  const double area = M_PI * (g.outer_radius * g.outer_radius - g.inner_radius * g.inner_radius);
  const double q =
      f.permeability * area * (f.bottom_pressure - f.top_pressure) / (f.viscosity * g.height);
  const BoundaryFluxes& b = flow.boundary_fluxes();
  EXPECT_NEAR(b.top, q, 1e-9 * q);
  EXPECT_NEAR(b.bottom, -q, 1e-9 * q);
  EXPECT_EQ(b.well, 0.0);
  EXPECT_EQ(b.outer, 0.0);
}

TEST(DarcyInput, RejectsImpossibleValues) {
  FlowParameters f;
  f.viscosity = 0.0;
  EXPECT_THROW(DarcyFlow(GridParameters{}, f), dem::InputError);
  f = FlowParameters{};
  f.compressibility = -1.0;
  EXPECT_THROW(DarcyFlow(GridParameters{}, f), dem::InputError);
  f = FlowParameters{};
  f.permeability = 0.0;
  try {
    DarcyFlow flow(GridParameters{}, f);
    FAIL();
  } catch (const dem::InputError& e) {
    EXPECT_EQ(e.parameter(), "SPF/Darcy flow/permeability");
  }
  GridParameters g;
  g.outer_radius = g.inner_radius;
  EXPECT_THROW(DarcyFlow(g, FlowParameters{}), dem::InputError);
  DarcyFlow flow(GridParameters{}, FlowParameters{});
  std::vector<double> k(flow.grid().n_blocks(), 1e-12);
  k[3] = -1.0;
  EXPECT_THROW(flow.set_permeability(k), dem::InputError);
  EXPECT_THROW(flow.set_outer_pressure_schedule({{0.0, 1.0}, {0.0, 2.0}}), dem::InputError);
  EXPECT_THROW(flow.advance(0.0), dem::InputError);
  EXPECT_THROW(flow.set_skeleton_compressibility(std::vector<double>(flow.grid().n_blocks(), -1.0)),
               dem::InputError);
  // All faces closed: no steady state.
  f = FlowParameters{};
  f.boundaries.well = f.boundaries.outer = FlowBoundary::no_flow;
  DarcyFlow closed(GridParameters{}, f);
  EXPECT_THROW(closed.solve_steady(), dem::InputError);
}

TEST(DarcyInput, ParametersRoundTrip) {
  dem::ParameterSchema schema;
  GridParameters::declare_parameters(schema);
  FlowParameters::declare_parameters(schema);
  dem::ParameterValues v = dem::default_values(schema);
  GridParameters g;
  g.parse_parameters(v);
  FlowParameters f;
  f.parse_parameters(v);
  EXPECT_EQ(g.n_r, 9);
  EXPECT_EQ(g.n_theta, 18);
  EXPECT_EQ(g.n_z, 2);
  EXPECT_NEAR(f.permeability, 0.6 * kDarcy, 1e-20);
  v.set("Fluid/viscosity", "-1");
  EXPECT_THROW(f.parse_parameters(v), dem::InputError);
}

}  // namespace
}  // namespace sandbridge::spf
