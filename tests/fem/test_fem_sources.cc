// Volume sources against closed forms on a column (rollers on the sides and at the bottom):
// - a uniform fluid source q between two drained ends, steady: p(y) = q mu / (2 k) y (H - y);
// - the column's own weight, a body force (0, -gamma): sigma_yy = gamma (H - y) (compression
//   positive) and the top settles by gamma H^2 / (2 M), M = K + 4G/3 the oedometric modulus.
// Taylor-Hood represents both (quadratic u, nodal pressures of a 1D Poisson problem) exactly, so
// the tolerances are near round-off.
#include <gtest/gtest.h>

#include <cmath>

#include "fem_test_util.h"

namespace sandbridge::fem {
namespace {

using namespace testing;

constexpr double kHeight = 2.0;  // m

BiotParameters column(unsigned int n_cells) {
  BiotParameters p;
  p.mesh.geometry = Geometry::column;
  p.mesh.width = 0.2;
  p.mesh.height = kHeight;
  p.mesh.n_width_cells = 1;
  p.mesh.n_height_cells = n_cells;
  p.material.youngs_modulus = 1.0e9;
  p.material.poisson_ratio = 0.25;
  p.material.biot_coefficient = 1.0;
  p.material.biot_modulus = 1.0e10;
  p.material.permeability = 1.0e-13;
  p.material.viscosity = 1.0e-3;
  p.solver.element = Element::taylor_hood;
  p.solver.mode = Mode::steady;
  p.boundary.mechanical = {mech(BoundaryId::bottom, MechanicalType::roller),
                           mech(BoundaryId::left, MechanicalType::roller),
                           mech(BoundaryId::right, MechanicalType::roller)};
  return p;
}

TEST(FemSources, UniformFluidSourceBetweenDrainedEndsGivesTheParabolicPressure) {
  BiotParameters p = column(8);
  p.sources.fluid_source = 1.0e-6;  // 1/s
  p.boundary.hydraulic = {hyd(BoundaryId::top, HydraulicType::pressure, 0.0),
                          hyd(BoundaryId::bottom, HydraulicType::pressure, 0.0)};
  p.boundary.mechanical.push_back(mech(BoundaryId::top, MechanicalType::free));
  BiotSolver<2> solver(p);
  solver.solve_steady();
  const double k_mu = p.material.permeability / p.material.viscosity;
  for (double y : {0.25 * kHeight, 0.5 * kHeight, 0.75 * kHeight}) {
    const double exact = p.sources.fluid_source / (2.0 * k_mu) * y * (kHeight - y);
    const double computed = solver.evaluate({{{0.1, y, 0.0}}})[0].pressure;
    EXPECT_NEAR(computed, exact, 1e-9 * exact) << "y = " << y;
  }
  // Everything injected leaves through the two ends. boundary_flux takes the gradient of the
  // pressure on the boundary faces, which for Q1 pressures is first-order accurate: the
  // shortfall is q h w (the end cells' secant slopes), halving with the cell size.
  double shortfall[2];
  for (int level = 0; level < 2; ++level) {
    BiotParameters pl = p;
    pl.mesh.n_height_cells = 8u << level;
    BiotSolver<2> s(pl);
    s.solve_steady();
    const double injected = p.sources.fluid_source * p.mesh.width * kHeight;
    shortfall[level] =
        injected - (s.boundary_flux(BoundaryId::top) + s.boundary_flux(BoundaryId::bottom));
  }
  const double h = kHeight / 8.0;
  EXPECT_NEAR(shortfall[0], p.sources.fluid_source * h * p.mesh.width, 1e-6 * shortfall[0]);
  EXPECT_NEAR(std::log2(shortfall[0] / shortfall[1]), 1.0, 1e-6);
}

TEST(FemSources, SelfWeightOfAColumnGivesTheLinearStressAndTheQuadraticSettlement) {
  BiotParameters p = column(4);
  const double gamma = 2.0e4;  // N/m^3, about 2 t/m^3 of rock
  p.sources.body_force = {{0.0, -gamma, 0.0}};
  p.boundary.hydraulic = {hyd(BoundaryId::top, HydraulicType::pressure, 0.0)};
  p.boundary.mechanical.push_back(mech(BoundaryId::top, MechanicalType::free));
  BiotSolver<2> solver(p);
  solver.solve_steady();
  const MaterialParameters& m = solver.parameters().material;
  const double oedometric = m.bulk_modulus() + 4.0 / 3.0 * m.shear_modulus();
  for (double y : {0.3, 1.0, 1.7}) {
    const FieldSample s = solver.evaluate({{{0.1, y, 0.0}}})[0];
    const double exact = gamma * (kHeight - y);
    EXPECT_NEAR(s.total_stress[1], exact, 1e-8 * gamma * kHeight) << "y = " << y;
    EXPECT_NEAR(s.pressure, 0.0, 1e-6);
  }
  const double settlement = -solver.evaluate({{{0.1, kHeight, 0.0}}})[0].displacement[1];
  const double exact = gamma * kHeight * kHeight / (2.0 * oedometric);
  EXPECT_NEAR(settlement, exact, 1e-8 * exact);
}

}  // namespace
}  // namespace sandbridge::fem
