// Sand production accounting: which grains leave, their mass, clusters and timing.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/production/sand_production.h"
#include "test_helpers.h"

namespace sandbridge::dem {
namespace {

constexpr double kR = 0.5e-3;
constexpr double kRho = 2650.0;

double sphere_mass(double r) {
  return kRho * 4.0 / 3.0 * M_PI * r * r * r;
}

ProductionParameters well_of_radius(double r) {
  ProductionParameters p;
  p.well_radius = r;
  p.check_interval = 1;
  return p;
}

TEST(SandProduction, GrainsInsideTheWellAreRemovedAndTheirMassCounted) {
  Simulation sim;
  testing::make_undamped(sim);
  // Centres at 1, 3, 5 and 7 mm from the axis (along different directions); well radius 4 mm.
  sim.add_particle({1e-3, 0, 0}, kR, kRho);
  sim.add_particle({0, -3e-3, 0}, 0.8 * kR, kRho);
  sim.add_particle({-5e-3, 0, 0}, kR, kRho);
  sim.add_particle({0, 7e-3, 0}, kR, kRho);
  sim.setup();
  SandProduction production(well_of_radius(4e-3));
  const ProductionEvent e = production.remove_produced(sim);
  EXPECT_EQ(e.grains, 2u);
  EXPECT_EQ(e.clusters, 2u);  // unbonded: each grain is its own cluster
  const double expected = sphere_mass(kR) + sphere_mass(0.8 * kR);
  EXPECT_NEAR(e.mass, expected, 1e-15 * expected);
  EXPECT_NEAR(production.cumulative_mass(), expected, 1e-15 * expected);
  EXPECT_TRUE(sim.particles().is_removed(0));
  EXPECT_TRUE(sim.particles().is_removed(1));
  EXPECT_FALSE(sim.particles().is_removed(2));
  EXPECT_FALSE(sim.particles().is_removed(3));
  // A second check finds nothing new.
  EXPECT_EQ(production.remove_produced(sim).grains, 0u);
  EXPECT_EQ(production.cumulative_grains(), 2u);
}

// A produced grain leaves the model at once: a grain pressed against it is free at the next
// step. Left in the neighbour list until the next rebuild, the removed grain would stay a fixed
// obstacle, and near equilibrium that rebuild may be thousands of steps away.
TEST(SandProduction, AProducedGrainExertsNoForceAtTheNextStep) {
  Simulation sim;
  testing::make_undamped(sim);
  // Grain 0 inside a 0.5 mm well, grain 1 outside it, overlapping grain 0 by 1 % of a radius.
  sim.add_particle({0, 0, 0}, kR, kRho);
  sim.add_particle({1.99 * kR, 0, 0}, kR, kRho);
  sim.setup();
  sim.step(1);
  ASSERT_GT(sim.particles().fx[1], 0.0);  // pushed away from grain 0
  SandProduction production(well_of_radius(0.5e-3));
  ASSERT_EQ(production.remove_produced(sim).grains, 1u);
  const double v_before = sim.particles().vx[1];
  sim.step(1);
  EXPECT_EQ(sim.particles().fx[1], 0.0);
  EXPECT_EQ(sim.particles().vx[1], v_before);
  EXPECT_EQ(sim.particles().vx[0], 0.0);  // at rest where it left
  EXPECT_EQ(sim.statistics().n_contacts, 0u);
}

TEST(SandProduction, BondedGrainsLeavingTogetherFormOneClusterAndBondsToTheRockAreCut) {
  Simulation sim;
  testing::make_undamped(sim);
  // A chain along x at y = 0: grains 0, 1 inside a 1.2 mm well, grain 2 outside; grain 3 inside
  // but on the other side, unbonded.
  for (int i = 0; i < 3; ++i)
    sim.add_particle({2.0 * kR * i, 0, 0}, kR, kRho);
  sim.add_particle({0, -3.0 * kR, 0}, kR, kRho);
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    sim.particles().flags[i] |= flag_fixed;
  sim.setup();
  BondParameters b;
  ASSERT_EQ(sim.bond_contacts(b, 7), 2u);  // 0-1 and 1-2 touch; 3 touches nothing

  SandProduction production(well_of_radius(1.6e-3));
  const ProductionEvent e = production.remove_produced(sim);
  EXPECT_EQ(e.grains, 3u);
  EXPECT_EQ(e.clusters, 2u);
  EXPECT_EQ(e.bonds_cut, 1u);  // 1-2
  EXPECT_EQ(sim.bonds().n_intact(), 0u);
  EXPECT_TRUE(sim.bonds().breaks.empty());  // produced, not failed
  ASSERT_EQ(production.clusters().size(), 2u);
  EXPECT_EQ(production.clusters()[0].grains, 2u);
  EXPECT_EQ(production.clusters()[1].grains, 1u);
  EXPECT_NEAR(production.clusters()[0].mass, 2.0 * sphere_mass(kR), 1e-15);
}

TEST(SandProduction, AFallingGrainIsProducedWithinOneStepOfTheFreeFallTime) {
  Simulation sim;
  sim.integration().local_damping = 0.0;
  sim.integration().gravity = {0.0, 0.0, -9.81};
  const double h = 0.01;  // centre 1 cm above the production face z = 0
  sim.add_particle({0, 0, h}, kR, kRho);
  sim.setup();
  ProductionParameters p;
  p.faces = parse_production_faces("0 0 0  0 0 -2", "faces");
  p.check_interval = 1;
  SandProduction production(p);
  production.step(sim, 40000);  // about 0.045 s at the automatic step
  ASSERT_EQ(production.grains().size(), 1u);
  const double t_exact = std::sqrt(2.0 * h / 9.81);
  EXPECT_NEAR(production.grains()[0].time, t_exact, 1.0001 * sim.time_step());
  EXPECT_LT(production.grains()[0].position.z, 0.0);
  // Rate over the whole fall: its mass over the elapsed time.
  const double now = sim.time();
  EXPECT_NEAR(production.rate_since(0.0, now), sphere_mass(kR) / now, 1e-12 * sphere_mass(kR));
  EXPECT_EQ(production.rate_since(production.grains()[0].time, now), 0.0);
}

TEST(SandProduction, BadInputNamesTheParameter) {
  EXPECT_THROW(parse_production_faces("0 0 0 0 0", "Sand production/production faces"), InputError);
  EXPECT_THROW(parse_production_faces("0 0 0 0 0 0", "Sand production/production faces"),
               InputError);
  EXPECT_THROW(parse_production_faces("0 0 0 0 0 1 7", "Sand production/production faces"),
               InputError);
  EXPECT_EQ(parse_production_faces(" ; 1 2 3 0 3 4 ;", "f").size(), 1u);
  EXPECT_NEAR(parse_production_faces("1 2 3 0 3 4", "f")[0].outward_normal.z, 0.8, 1e-15);
  ProductionParameters p;
  p.well_radius = -1.0;
  try {
    p.check();
    FAIL() << "a negative well radius must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), "Sand production/well radius");
  }
  ParameterSchema schema;
  ProductionParameters::declare_parameters(schema);
  ParameterValues v = default_values(schema);
  v.set("Sand production/production faces", "0 0 0 1 0 0; 0 0 0 0 1");
  EXPECT_THROW(ProductionParameters{}.parse_parameters(v), InputError);
}

}  // namespace
}  // namespace sandbridge::dem
