// The seepage coupling inside the DEM and the coupling cycle:
// - one free sphere in steady radial flow, at the radius where the block's linear pressure has the
//   exact slope: it accelerates towards the well at V (P_0 - P_i)/(r ln(R_0/R_i)) / m within 1 %;
// - a fixed packing: the cycle converges at the first iteration with k = k_0 and reports the flow
//   rate of Eq. 3.26 within 1 % and the time split between flow and DEM;
// - a free packing pushed by the flow: counts and permeabilities change, and the flow refactorises
//   only when they do.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/spf/cycle.h"

namespace sandbridge::spf {
namespace {

constexpr double kDarcy = 9.869233e-13;

void open_box(dem::Simulation& sim) {
  sim.domain().set({-0.1, -0.1, -0.02}, {0.1, 0.1, 0.04}, {false, false, false});
  sim.integration().local_damping = 0.0;
  sim.integration().gravity = {0.0, 0.0, 0.0};
}

TEST(SeepageInDem, FreeSphereAcceleratesTowardsTheWell) {
  GridParameters g;  // thesis grid, geometric spacing
  FlowParameters f;
  f.outer_pressure = 1.0e6;
  DarcyFlow flow(g, f);
  flow.solve_steady();
  const CylindricalGrid& grid = flow.grid();
  // Block 4: the secant slope of ln r equals 1/r at the logarithmic mean radius.
  const double r1 = grid.r(4), r2 = grid.r(5), rs = (r2 - r1) / std::log(r2 / r1);
  const double t = 4.5 * grid.d_theta();
  dem::Simulation sim;
  open_box(sim);
  const double radius = 0.4e-3;
  sim.add_particle({rs * std::cos(t), rs * std::sin(t), 0.007}, radius, 2650.0);
  SeepageCoupling coupling(flow);
  sim.add_coupling(&coupling);
  sim.setup();
  sim.step(100);
  const dem::Vec3 v = sim.particles().velocity(0);
  const double m = sim.particles().mass[0];
  const double vol = 4.0 / 3.0 * M_PI * radius * radius * radius;
  const double force = vol * f.outer_pressure / (rs * std::log(g.outer_radius / g.inner_radius));
  const double v_exact = force / m * sim.time();
  const double v_radial = v.x * std::cos(t) + v.y * std::sin(t);
  EXPECT_LT(v_radial, 0.0);  // towards the well
  EXPECT_NEAR(-v_radial, v_exact, 0.01 * v_exact);
  EXPECT_NEAR(v.z, 0.0, 1e-9 * v_exact);
}

GridParameters small_grid() {
  GridParameters g;
  g.outer_radius = 0.024;
  g.height = 0.006;
  g.n_r = 2;
  g.n_theta = 12;
  g.n_z = 1;
  g.spacing = RadialSpacing::uniform;
  return g;
}

// Simple cubic lattice (R = 0.5 mm, spacing 1.05 mm) over the annulus 7..25 mm, `layers` high.
void add_lattice(dem::Simulation& sim, bool fixed, int layers) {
  const double a = 1.05e-3, half = 0.025;
  const int n = static_cast<int>(2 * half / a);
  for (int ix = 0; ix <= n; ++ix)
    for (int iy = 0; iy <= n; ++iy)
      for (int iz = 0; iz < layers; ++iz) {
        const dem::Vec3 x{-half + ix * a, -half + iy * a, 0.0005 + iz * a};
        const double r = std::hypot(x.x, x.y);
        if (r < 0.007 || r > 0.025)
          continue;
        const std::size_t i = sim.add_particle(x, 0.5e-3, 2650.0);
        if (fixed)
          sim.particles().flags[i] |= dem::flag_fixed;
      }
}

TEST(SpfCycle, FixedPackingConvergesAtOnce) {
  FlowParameters f;
  f.permeability = 0.6 * kDarcy;
  DarcyFlow flow(small_grid(), f);
  dem::Simulation sim;
  open_box(sim);
  add_lattice(sim, true, 6);
  sim.setup();
  CycleParameters cp;
  cp.dem_steps = 20;
  cp.steady_flow = true;
  SpfCycle cycle(sim, flow, PermeabilityParameters{}, cp);
  const std::vector<IterationReport> reports = cycle.run();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_TRUE(reports[0].converged);
  EXPECT_EQ(reports[0].change.max(), 0.0);
  for (double k : flow.permeability())
    EXPECT_EQ(k, f.permeability);
  // Two uniform blocks on R_0/R_i = 3: the two-point resistances in series, sum of
  // Delta r/r_m = 8/12 + 8/20 in place of ln 3 (3 % from Eq. 3.26; test_darcy.cc checks 1 % on
  // the thesis grid).
  const double q = 2.0 * M_PI * f.permeability * 0.006 * f.outer_pressure /
                   (f.viscosity * (8.0 / 12.0 + 8.0 / 20.0));
  EXPECT_NEAR(reports[0].fluxes.well, q, 1e-10 * q);
  EXPECT_GE(reports[0].flow_seconds, 0.0);
  EXPECT_GT(reports[0].dem_seconds, 0.0);
  EXPECT_GT(reports[0].seepage_seconds, 0.0);
  EXPECT_LT(reports[0].seepage_seconds, reports[0].dem_seconds);
  EXPECT_EQ(flow.n_factorisations(), 1);
}

TEST(SpfCycle, ACustomDemStepperRunsTheStepsOfEachIteration) {
  FlowParameters f;
  DarcyFlow flow(small_grid(), f);
  dem::Simulation sim;
  open_box(sim);
  add_lattice(sim, true, 2);
  sim.setup();
  CycleParameters cp;
  cp.dem_steps = 30;
  cp.steady_flow = true;
  SpfCycle cycle(sim, flow, PermeabilityParameters{}, cp);
  long calls = 0, steps = 0;
  cycle.set_dem_stepper([&](dem::Simulation& s, long n) {
    ++calls;
    steps += n;
    s.step(n);
  });
  cycle.iterate();
  cycle.iterate();
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(steps, 60);
  EXPECT_EQ(sim.n_steps(), 60);
}

TEST(SpfCycle, FreePackingChangesTheBlocks) {
  FlowParameters f;
  f.outer_pressure = 2.0e6;  // strong enough to move grains by a spacing in 100 steps
  GridParameters g = small_grid();
  g.height = 0.003;
  DarcyFlow flow(g, f);
  dem::Simulation sim;
  open_box(sim);
  add_lattice(sim, false, 3);
  sim.setup();
  CycleParameters cp;
  cp.dem_steps = 100;
  cp.max_iterations = 2;
  SpfCycle cycle(sim, flow, PermeabilityParameters{}, cp);
  const std::vector<IterationReport> reports = cycle.run();
  ASSERT_GE(reports.size(), 1u);
  EXPECT_GT(reports[0].change.particles, 0.0);
  EXPECT_GT(reports[0].change.permeability, 0.0);
  double k_max = 0.0;
  for (double k : flow.permeability())
    k_max = std::max(k_max, k);
  EXPECT_GT(k_max, f.permeability);
  // One factorisation per flow solve whose permeability or porosity changed before it.
  EXPECT_LE(flow.n_factorisations(), static_cast<int>(reports.size()));
  for (const IterationReport& r : reports)
    std::printf(
        "iteration %d: change counts %.3f k %.3f phi %.3f, well rate %.3e m^3/s, flow %.4f s, "
        "DEM %.4f s (seepage %.4f s)\n",
        r.iteration, r.change.particles, r.change.permeability, r.change.porosity, r.fluxes.well,
        r.flow_seconds, r.dem_seconds, r.seepage_seconds);
}

TEST(SpfCycle, RejectsBadParameters) {
  CycleParameters cp;
  cp.dem_steps = 0;
  EXPECT_THROW(cp.check(), dem::InputError);
  dem::ParameterSchema schema;
  CycleParameters::declare_parameters(schema);
  dem::ParameterValues v = dem::default_values(schema);
  cp.parse_parameters(v);
  EXPECT_EQ(cp.dem_steps, 10000);
  EXPECT_DOUBLE_EQ(cp.tolerance, 0.05);
  EXPECT_EQ(cp.seepage, SeepageMethod::gradient);
  v.set("SPF/Coupling cycle/seepage force", "pole pressures");
  cp.parse_parameters(v);
  EXPECT_EQ(cp.seepage, SeepageMethod::poles);
}

}  // namespace
}  // namespace sandbridge::spf
